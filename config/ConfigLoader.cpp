// Loads qrecoverd.toml: parse, reject keys the schema does not know, read every key the file
// sets (the rest keep their defaults), then run the cross-field checks on the result. Every
// error is collected; a Config is returned only if there are none.
#include "config/ConfigLoader.hpp"

#include <toml++/toml.h>

#include "config/BoundedFile.hpp"
#include "config/CrossFieldChecks.hpp"
#include "config/ErrorList.hpp"
#include "config/Schema.hpp"
#include "config/TomlRead.hpp"

namespace qrecover::config {

namespace {

std::string knownSections() {
  std::string names;
  for (const auto& section : sections()) {
    names += (names.empty() ? "" : ", ") + std::string(section.name);
  }
  return names;
}

std::string knownKeys(std::string_view section) {
  std::string names;
  for (const auto& spec : schema()) {
    if (spec.section == section) {
      names += (names.empty() ? "" : ", ") + std::string(spec.name);
    }
  }
  return names;
}

// Keys the schema does not know are errors, not ignored: a misspelt key would otherwise
// silently leave its default in force.
void reportUnknownKeys(const toml::table& root, ErrorList& errors) {
  for (const auto& [key, node] : root) {
    const std::string section(key.str());
    if (findSection(section) == nullptr) {
      const std::string what = node.is_table() ? "[" + section + "] is an unknown section"
                                               : section + " is an unknown top-level key";
      errors.add(positionOf(key.source()), section, what + ": allowed sections " + knownSections());
      continue;
    }
    const auto* table = node.as_table();
    if (table == nullptr) {
      errors.add(positionOf(node.source()), section,
                 section + " has the wrong type (" + nodeTypeName(node) + "): allowed a table [" +
                     section + "]");
      continue;
    }
    for (const auto& [name, value] : *table) {
      if (findKey(section, name.str()) == nullptr) {
        const std::string dotted = section + "." + std::string(name.str());
        errors.add(
            positionOf(name.source()), dotted,
            dotted + " is an unknown key in [" + section + "]: allowed keys " + knownKeys(section));
      }
    }
  }
}

// The node of "section.name" or "section.name[index]", if the file has it.
const toml::node* findNode(const toml::table& root, const std::string& key) {
  const auto dot = key.find('.');
  if (dot == std::string::npos) {
    return nullptr;
  }
  const auto bracket = key.find('[', dot);
  const auto* section = root.get_as<toml::table>(key.substr(0, dot));
  if (section == nullptr) {
    return nullptr;
  }
  const auto* node = section->get(key.substr(dot + 1, bracket - dot - 1));
  if (node == nullptr || bracket == std::string::npos) {
    return node;
  }
  const auto index = std::stoul(key.substr(bracket + 1));
  const auto* array = node->as_array();
  return array != nullptr && index < array->size() ? array->get(index) : node;
}

// Where to point a cross-field issue: at the key if the file sets it, else at the key it
// conflicts with, else at the whole file (both are defaults).
SourcePosition locate(const toml::table& root, const CrossFieldIssue& issue) {
  for (const auto& key : {issue.key, issue.other_key}) {
    if (const auto* node = findNode(root, key)) {
      return positionOf(node->source());
    }
  }
  return {};
}

LoadResult fileError(const std::string& file, std::string message) {
  ErrorList errors(file);
  errors.add({}, "", std::move(message));
  return {std::nullopt, errors.take()};
}

// TOML forbids control characters in strings and comments; a NUL would also cut a path short
// where it reaches the C library. toml++ lets some through, so the text is checked first.
std::optional<SourcePosition> firstNulByte(std::string_view text) {
  SourcePosition position{1, 1};
  for (const char c : text) {
    if (c == '\0') {
      return position;
    }
    if (c == '\n') {
      ++position.line;
      position.column = 1;
    } else {
      ++position.column;
    }
  }
  return std::nullopt;
}

}  // namespace

LoadResult loadString(std::string_view text, std::string_view source_name) {
  ErrorList errors{std::string(source_name)};
  if (const auto nul = firstNulByte(text)) {
    errors.add(*nul, "", "a NUL byte: not allowed anywhere in a TOML file");
    return {std::nullopt, errors.take()};
  }
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    errors.add(positionOf(error.source()), "", "syntax error: " + std::string(error.description()));
    return {std::nullopt, errors.take()};
  }

  reportUnknownKeys(root, errors);
  Config config = defaults();
  for (const auto& spec : schema()) {
    const auto* section = root.get_as<toml::table>(spec.section);
    const auto* node = section != nullptr ? section->get(spec.name) : nullptr;
    if (node == nullptr) {
      continue;  // a missing key keeps its default
    }
    if (const auto value = readValue(spec, *node, errors)) {
      spec.binding.assign(config, *value);
    }
  }
  for (const auto& issue : checkCrossFields(config)) {
    errors.add(locate(root, issue), issue.key, issue.message);
  }

  if (!errors.empty()) {
    return {std::nullopt, errors.take()};
  }
  return {std::move(config), {}};
}

LoadResult loadFile(const std::filesystem::path& path) {
  std::string error;
  const std::optional<std::string> contents = readBoundedRegularFile(path, kMaxConfigBytes, error);
  if (!contents) {
    return fileError(path.string(), error);
  }
  return loadString(*contents, path.string());
}

}  // namespace qrecover::config
