cmap_test(team_test team_test.cpp DEPS cmap_consensus cmap_io)
cmap_test(coarse_test coarse_test.cpp DEPS cmap_consensus cmap_io)
cmap_test(ordering_test ordering_test.cpp DEPS cmap_consensus)
cmap_test(local_problem_test local_problem_test.cpp DEPS cmap_consensus cmap_io)
