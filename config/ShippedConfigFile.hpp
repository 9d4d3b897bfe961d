#pragma once
// The shipped config/qrecoverd.toml in the source tree, for the development tools and tests that
// fly the embedded defaults and need the files beside them (the guard table). Only targets that
// link qrecover_shipped_config_file see it; no installed program does (the package check looks
// for the source folder in every installed binary).
#include <filesystem>

#ifndef QRECOVER_SHIPPED_CONFIG_FILE
#error "link qrecover_shipped_config_file: development tools and tests only"
#endif

namespace qrecover::config {

inline std::filesystem::path shippedConfigFile() {
  return QRECOVER_SHIPPED_CONFIG_FILE;
}

}  // namespace qrecover::config
