# Keystores for DDS Security (keystore.h); OpenSSL stays inside this library.
cmap_library(cmap_security
  SOURCES keystore.cpp openssl_util.cpp permission_documents.cpp
  DEPS cmap_common cmap_io fmt::fmt
  PRIVATE_DEPS OpenSSL::Crypto)
