# Peers over DDS. Every test that opens DDS entities uses its own domain id
# (150..169) and loopback only, so parallel ctest runs never cross-talk.
cmap_test(peers_conversions_test conversions_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_dds_transport_test dds_transport_test.cpp DEPS cmap_dds cmap_dds_idl)
