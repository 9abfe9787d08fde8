#include "icub_limbs.hpp"

#include "wbe/yaml/strict_yaml.hpp"

#ifndef WBE_SOURCE_DIR
#error "icub_limbs.cpp needs WBE_SOURCE_DIR (the source tree holding config/icub.yaml)"
#endif

namespace wbe::test {

std::vector<core::LimbSpec> LoadLimbs(const std::filesystem::path& config_file) {
  const yaml::Reader reader(config_file.string());
  const YAML::Node root = reader.Parse(yaml::ReadFile(config_file.string(), "configuration file"));
  std::vector<core::LimbSpec> limbs;
  reader.ForEachKey(root, "", {}, [&](const std::string& key, const YAML::Node& value,
                                      const std::string& path) {
    if (key != "limbs") {
      return;  // the rest of the file is the service's (service/config.hpp)
    }
    reader.ForEachKey(value, path, {}, [&](const std::string& name, const YAML::Node& joints,
                                           const std::string& limb_path) {
      limbs.push_back({name, reader.Strings(joints, limb_path)});
    });
  });
  return limbs;
}

std::vector<core::LimbSpec> IcubLimbs() {
  return LoadLimbs(std::filesystem::path(WBE_SOURCE_DIR) / "config" / "icub.yaml");
}

}  // namespace wbe::test
