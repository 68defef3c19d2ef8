# The distributed solver (issue 3) lands here; it links cmap_graph and never DDS.
