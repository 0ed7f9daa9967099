#pragma once
// A recording's meta.yaml as the pipeline reads it (yaml-cpp stays inside the pipeline's .cpp files).

#include <string>

#include <yaml-cpp/yaml.h>

namespace navcal::tools {

/// meta.yaml's top-level map; an empty map when the text is not YAML or not a map (a damaged
/// meta.yaml states nothing, and every reader keeps its defaults).
inline YAML::Node MetaMap(const std::string& meta_text) {
  try {
    YAML::Node meta = YAML::Load(meta_text);
    if (meta.IsMap()) return meta;
  } catch (const YAML::Exception&) {
  }
  return YAML::Node(YAML::NodeType::Map);
}

}  // namespace navcal::tools
