cmap_test(keystore_test keystore_test.cpp DEPS cmap_security OpenSSL::Crypto)
add_dependencies(keystore_test cmap)
