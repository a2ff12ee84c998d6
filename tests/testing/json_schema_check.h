// Tests only (header-only, not part of rio10_server): checks a JSON value against the JSON
// Schemas of schemas/ (draft 2020-12), for the subset of keywords those files use: $ref
// (same file or a relative file, with a JSON-pointer fragment), type, enum, const, required,
// properties, additionalProperties, items, minItems, maxItems, minimum, maximum,
// exclusiveMinimum, minLength, maxLength, pattern, oneOf, anyOf. Any other assertion keyword
// is reported as unsupported, so a schema cannot rely on a rule this checker skips.
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace rio10::testing {

class JsonSchemaChecker {
 public:
  // Problems of `value` against the schema file `schema_path` ("" when valid). Each names the
  // JSON pointer of the value and the rule it breaks.
  // `pointer` selects a part of the file, e.g. "/$defs/brief".
  std::vector<std::string> Check(const nlohmann::json& value,
                                 const std::filesystem::path& schema_path,
                                 const std::string& pointer = "") {
    std::vector<std::string> problems;
    const std::filesystem::path file = std::filesystem::weakly_canonical(schema_path);
    std::filesystem::path target_file;
    const nlohmann::json* schema = Resolve("#" + pointer, file, &target_file, &problems);
    if (schema != nullptr) Validate(value, *schema, target_file, "", &problems);
    return problems;
  }

  static std::string Join(const std::vector<std::string>& problems) {
    std::string out;
    for (const std::string& p : problems) out += p + "\n";
    return out;
  }

 private:
  const nlohmann::json* Document(const std::filesystem::path& file,
                                 std::vector<std::string>* problems) {
    auto found = documents_.find(file.string());
    if (found != documents_.end()) return &found->second;
    std::ifstream in(file);
    if (!in) {
      problems->push_back(file.string() + ": schema file not found");
      return nullptr;
    }
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json parsed = nlohmann::json::parse(text.str(), nullptr, false);
    if (parsed.is_discarded()) {
      problems->push_back(file.string() + ": not valid JSON");
      return nullptr;
    }
    return &documents_.emplace(file.string(), std::move(parsed)).first->second;
  }

  // Resolves `ref` from the document `file`; sets *target_file.
  const nlohmann::json* Resolve(const std::string& ref, const std::filesystem::path& file,
                                std::filesystem::path* target_file,
                                std::vector<std::string>* problems) {
    const std::size_t hash = ref.find('#');
    const std::string file_part = ref.substr(0, hash);
    const std::string pointer = hash == std::string::npos ? "" : ref.substr(hash + 1);
    *target_file = file_part.empty()
                       ? file
                       : std::filesystem::weakly_canonical(file.parent_path() / file_part);
    const nlohmann::json* document = Document(*target_file, problems);
    if (document == nullptr) return nullptr;
    if (pointer.empty()) return document;
    try {
      return &document->at(nlohmann::json::json_pointer(pointer));
    } catch (const std::exception&) {
      problems->push_back(file.string() + ": $ref '" + ref + "' points at nothing");
      return nullptr;
    }
  }

  static bool HasType(const nlohmann::json& value, const std::string& type) {
    if (type == "null") return value.is_null();
    if (type == "boolean") return value.is_boolean();
    if (type == "object") return value.is_object();
    if (type == "array") return value.is_array();
    if (type == "string") return value.is_string();
    if (type == "number") return value.is_number();
    if (type == "integer") {
      if (value.is_number_integer()) return true;
      if (!value.is_number_float()) return false;
      const double v = value.get<double>();
      return v == static_cast<double>(static_cast<long long>(v));
    }
    return false;
  }

  static std::size_t CodePoints(const std::string& text) {
    std::size_t n = 0;
    for (unsigned char c : text) n += (c & 0xC0) != 0x80;
    return n;
  }

  void Validate(const nlohmann::json& value, const nlohmann::json& schema,
                const std::filesystem::path& file, const std::string& at,
                std::vector<std::string>* problems) {
    const std::string where = at.empty() ? "/" : at;
    if (schema.is_boolean()) {
      if (!schema.get<bool>()) problems->push_back(where + ": no value is allowed here");
      return;
    }
    if (!schema.is_object()) {
      problems->push_back(file.string() + ": a schema is not an object at " + where);
      return;
    }
    static const std::set<std::string> kAnnotations = {
        "$schema", "$id", "$defs", "$comment", "title", "description", "default", "examples"};
    for (const auto& [key, rule] : schema.items()) {
      if (kAnnotations.count(key)) continue;
      if (key == "$ref") {
        std::filesystem::path target_file;
        const nlohmann::json* target =
            Resolve(rule.get<std::string>(), file, &target_file, problems);
        if (target != nullptr) Validate(value, *target, target_file, at, problems);
      } else if (key == "type") {
        bool ok = false;
        if (rule.is_string()) {
          ok = HasType(value, rule.get<std::string>());
        } else {
          for (const auto& t : rule) ok = ok || HasType(value, t.get<std::string>());
        }
        if (!ok)
          problems->push_back(where + ": " + value.dump().substr(0, 80) + " is not of type " +
                              rule.dump());
      } else if (key == "enum") {
        bool ok = false;
        for (const auto& option : rule) ok = ok || option == value;
        if (!ok)
          problems->push_back(where + ": " + value.dump().substr(0, 80) + " is not one of " +
                              rule.dump());
      } else if (key == "const") {
        if (rule != value)
          problems->push_back(where + ": " + value.dump().substr(0, 80) + " is not " + rule.dump());
      } else if (key == "required") {
        if (!value.is_object()) continue;
        for (const auto& name : rule) {
          if (!value.contains(name.get<std::string>())) {
            problems->push_back(where + ": required member '" + name.get<std::string>() +
                                "' is missing");
          }
        }
      } else if (key == "properties") {
        if (!value.is_object()) continue;
        for (const auto& [name, sub] : rule.items()) {
          if (value.contains(name)) Validate(value[name], sub, file, at + "/" + name, problems);
        }
      } else if (key == "additionalProperties") {
        if (!value.is_object()) continue;
        const nlohmann::json known = schema.value("properties", nlohmann::json::object());
        for (const auto& [name, member] : value.items()) {
          if (known.contains(name)) continue;
          if (rule.is_boolean() && !rule.get<bool>()) {
            problems->push_back(where + ": member '" + name + "' is not in the schema");
          } else {
            Validate(member, rule, file, at + "/" + name, problems);
          }
        }
      } else if (key == "items") {
        if (!value.is_array()) continue;
        for (std::size_t i = 0; i < value.size(); ++i) {
          Validate(value[i], rule, file, at + "/" + std::to_string(i), problems);
        }
      } else if (key == "minItems" || key == "maxItems") {
        if (!value.is_array()) continue;
        const std::size_t limit = rule.get<std::size_t>();
        if (key == "minItems" ? value.size() < limit : value.size() > limit) {
          problems->push_back(where + ": " + std::to_string(value.size()) + " items breaks " + key +
                              " " + rule.dump());
        }
      } else if (key == "minimum" || key == "maximum" || key == "exclusiveMinimum") {
        if (!value.is_number()) continue;
        const double v = value.get<double>(), limit = rule.get<double>();
        const bool ok = key == "minimum" ? v >= limit : key == "maximum" ? v <= limit : v > limit;
        if (!ok)
          problems->push_back(where + ": " + value.dump() + " breaks " + key + " " + rule.dump());
      } else if (key == "minLength" || key == "maxLength") {
        if (!value.is_string()) continue;
        const std::size_t n = CodePoints(value.get<std::string>()), limit = rule.get<std::size_t>();
        if (key == "minLength" ? n < limit : n > limit) {
          problems->push_back(where + ": length " + std::to_string(n) + " breaks " + key + " " +
                              rule.dump());
        }
      } else if (key == "pattern") {
        if (!value.is_string()) continue;
        if (!std::regex_search(value.get<std::string>(), std::regex(rule.get<std::string>()))) {
          problems->push_back(where + ": " + value.dump().substr(0, 80) + " does not match " +
                              rule.dump());
        }
      } else if (key == "oneOf" || key == "anyOf") {
        int matches = 0;
        std::vector<std::string> branch_problems;
        for (const auto& branch : rule) {
          std::vector<std::string> sub;
          Validate(value, branch, file, at, &sub);
          if (sub.empty()) {
            ++matches;
          } else {
            branch_problems.push_back(sub.front());
          }
        }
        if (key == "oneOf" ? matches != 1 : matches == 0) {
          std::string detail;
          for (const std::string& p : branch_problems) detail += " [" + p + "]";
          problems->push_back(where + ": matches " + std::to_string(matches) + " branches of " +
                              key + detail);
        }
      } else {
        problems->push_back(file.string() + ": unsupported schema keyword '" + key + "' at " +
                            where);
      }
    }
  }

  std::map<std::string, nlohmann::json> documents_;
};

}  // namespace rio10::testing
