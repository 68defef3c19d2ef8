cmap_test(scene_test scene_test.cpp DEPS cmap_simulation)
