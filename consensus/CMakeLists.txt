# The distributed solver. Transport-agnostic: links cmap_graph, never DDS.
cmap_library(cmap_consensus
  SOURCES messages.cpp in_process_bus.cpp ordering.cpp local_problem.cpp agent.cpp
          agent_protocol.cpp agent_solve.cpp coarse.cpp partition.cpp task_pool.cpp team.cpp
  DEPS cmap_graph fmt::fmt Threads::Threads)
