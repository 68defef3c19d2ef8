cmap_test(team_test team_test.cpp DEPS cmap_consensus cmap_io)
