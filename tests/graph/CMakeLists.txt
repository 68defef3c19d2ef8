cmap_test(key_test key_test.cpp DEPS cmap_graph)
cmap_test(information_test information_test.cpp DEPS cmap_graph)
cmap_test(pose_graph_test pose_graph_test.cpp DEPS cmap_graph)
