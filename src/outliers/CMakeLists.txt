cmap_library(cmap_outliers
  SOURCES chi2_quantile.cpp segments.cpp consistency.cpp max_clique.cpp pcm.cpp team_pcm.cpp separator_filter.cpp
  DEPS cmap_common cmap_geometry cmap_graph
  PRIVATE_DEPS fmt::fmt)
