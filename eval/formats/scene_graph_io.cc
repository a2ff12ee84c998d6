#include "eval/formats/scene_graph_io.h"

#include <set>
#include <unordered_map>

#include "eval/formats/json_file.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

using nlohmann::json;

// What a JSON value is, for messages ("got 12", "got an array").
std::string Describe(const json& value) {
  if (value.is_string()) {
    std::string text = value.get<std::string>();
    if (text.size() > 40) text = text.substr(0, 40) + "...";
    return "\"" + text + "\"";
  }
  if (value.is_array()) return "an array";
  if (value.is_object()) return "an object";
  return value.dump();
}

Error PathError(std::string_view file, const std::string& path, const std::string& what) {
  return Error{std::string(file) + ": " + (path.empty() ? "/" : path) + ": " + what};
}

// An id spelled as a string or a non-negative integer.
bool IdOf(const json& value, std::string* id) {
  if (value.is_string() && !value.get<std::string>().empty()) {
    *id = value.get<std::string>();
    return true;
  }
  if (value.is_number_integer() || value.is_number_unsigned()) {
    const auto number = value.get<long long>();
    if (number < 0) return false;
    *id = std::to_string(number);
    return true;
  }
  return false;
}

// The "scans" array of a 3DSSG document, or an error.
Expected<const json*> ScansOf(const json& document, std::string_view name) {
  if (!document.is_object())
    return PathError(name, "", "expected an object, got " + Describe(document));
  const auto it = document.find("scans");
  if (it == document.end()) return PathError(name, "", "missing key \"scans\"");
  if (!it->is_array()) return PathError(name, "/scans", "expected an array, got " + Describe(*it));
  return &*it;
}

}  // namespace

const SceneGraph* SceneGraphs::Find(std::string_view scan) const {
  for (const ScanGraph& entry : scans) {
    if (entry.scan == scan) return &entry.graph;
  }
  return nullptr;
}

namespace {

// The object list of one scan: its nodes and the set of their ids.
Status ParseObjects(const json& entry, std::string_view objects_name, const std::string& path,
                    ScanGraph& scan_graph, std::set<std::string>& ids) {
  const auto list = entry.find("objects");
  if (list == entry.end()) return PathError(objects_name, path, "missing key \"objects\"");
  if (!list->is_array())
    return PathError(objects_name, path + "/objects", "expected an array, got " + Describe(*list));
  for (std::size_t o = 0; o < list->size(); ++o) {
    const json& object = (*list)[o];
    const std::string object_path = path + "/objects/" + std::to_string(o);
    if (!object.is_object())
      return PathError(objects_name, object_path, "expected an object, got " + Describe(object));
    SceneGraphNode node;
    const auto id = object.find("id");
    if (id == object.end()) return PathError(objects_name, object_path, "missing key \"id\"");
    if (!IdOf(*id, &node.id)) {
      return PathError(objects_name, object_path + "/id",
                       "expected an id (a string or a non-negative integer), got " + Describe(*id));
    }
    const auto label = object.find("label");
    if (label == object.end()) return PathError(objects_name, object_path, "missing key \"label\"");
    if (!label->is_string() || label->get<std::string>().empty()) {
      return PathError(objects_name, object_path + "/label",
                       "expected a non-empty string, got " + Describe(*label));
    }
    node.label = label->get<std::string>();
    if (!ids.insert(node.id).second) {
      return PathError(
          objects_name, object_path + "/id",
          "object id \"" + node.id + "\" appears twice in scan \"" + scan_graph.scan + "\"");
    }
    scan_graph.graph.nodes.push_back(std::move(node));
  }
  return OkStatus();
}

// Scans, nodes, and per scan the set of its object ids (what relationships may name).
struct ParsedObjects {
  SceneGraphs graphs;
  std::unordered_map<std::string, std::size_t> scan_index;
  std::vector<std::set<std::string>> ids_of_scan;
};

Status ParseObjectsDocument(const json& objects, std::string_view objects_name,
                            ParsedObjects& out) {
  const auto object_scans = ScansOf(objects, objects_name);
  if (!object_scans.ok()) return object_scans.error();
  for (std::size_t s = 0; s < (*object_scans)->size(); ++s) {
    const json& entry = (**object_scans)[s];
    const std::string path = "/scans/" + std::to_string(s);
    if (!entry.is_object())
      return PathError(objects_name, path, "expected an object, got " + Describe(entry));
    const auto scan = entry.find("scan");
    if (scan == entry.end() || !scan->is_string() || scan->get<std::string>().empty()) {
      return PathError(objects_name, path + "/scan",
                       scan == entry.end() ? "missing key \"scan\""
                                           : "expected a non-empty string, got " + Describe(*scan));
    }
    const std::string scan_id = scan->get<std::string>();
    if (!out.scan_index.emplace(scan_id, out.graphs.scans.size()).second) {
      return PathError(objects_name, path + "/scan",
                       "scan \"" + scan_id + "\" appears twice (first at /scans/" +
                           std::to_string(out.scan_index[scan_id]) + ")");
    }
    ScanGraph scan_graph{scan_id, {}};
    std::set<std::string> ids;
    if (Status st = ParseObjects(entry, objects_name, path, scan_graph, ids); !st.ok()) return st;
    out.ids_of_scan.push_back(std::move(ids));
    out.graphs.scans.push_back(std::move(scan_graph));
  }
  return OkStatus();
}

// One [subject_id, object_id, predicate_id, "predicate name"] entry.
Expected<SceneGraphRelationship> ParseRelationship(
    const json& relation, std::string_view relationships_name, const std::string& relation_path,
    const std::set<std::string>& ids, const std::string& scan_id, std::string_view objects_name) {
  if (!relation.is_array() || relation.size() < 3 || relation.size() > 4) {
    return PathError(relationships_name, relation_path,
                     "expected [subject_id, object_id, predicate_id, \"predicate name\"], got " +
                         Describe(relation));
  }
  SceneGraphRelationship edge;
  for (int k = 0; k < 2; ++k) {
    std::string* id = k == 0 ? &edge.subject_id : &edge.object_id;
    const std::string id_path = relation_path + "/" + std::to_string(k);
    if (!IdOf(relation[k], id)) {
      return PathError(relationships_name, id_path,
                       "expected an object id, got " + Describe(relation[k]));
    }
    if (!ids.contains(*id)) {
      return PathError(relationships_name, id_path,
                       "object id \"" + *id + "\" is not an object of scan \"" + scan_id +
                           "\" in " + std::string(objects_name));
    }
  }
  if (relation.size() == 4) {
    if (!relation[3].is_string() || relation[3].get<std::string>().empty()) {
      return PathError(
          relationships_name, relation_path + "/3",
          "expected the predicate name (a non-empty string), got " + Describe(relation[3]));
    }
    edge.predicate = relation[3].get<std::string>();
  } else if (!IdOf(relation[2], &edge.predicate)) {
    return PathError(relationships_name, relation_path + "/2",
                     "expected a predicate id, got " + Describe(relation[2]));
  }
  return edge;
}

Status ParseRelationshipsDocument(const json& relationships, std::string_view relationships_name,
                                  std::string_view objects_name, ParsedObjects& parsed) {
  const auto relation_scans = ScansOf(relationships, relationships_name);
  if (!relation_scans.ok()) return relation_scans.error();
  std::set<std::string> seen_relation_scans;
  for (std::size_t s = 0; s < (*relation_scans)->size(); ++s) {
    const json& entry = (**relation_scans)[s];
    const std::string path = "/scans/" + std::to_string(s);
    if (!entry.is_object())
      return PathError(relationships_name, path, "expected an object, got " + Describe(entry));
    const auto scan = entry.find("scan");
    if (scan == entry.end() || !scan->is_string()) {
      return PathError(relationships_name, path + "/scan",
                       scan == entry.end() ? "missing key \"scan\""
                                           : "expected a string, got " + Describe(*scan));
    }
    const std::string scan_id = scan->get<std::string>();
    const auto index = parsed.scan_index.find(scan_id);
    if (index == parsed.scan_index.end()) {
      return PathError(relationships_name, path + "/scan",
                       "scan \"" + scan_id + "\" is not in " + std::string(objects_name));
    }
    if (!seen_relation_scans.insert(scan_id).second) {
      return PathError(relationships_name, path + "/scan",
                       "scan \"" + scan_id + "\" appears twice");
    }
    const auto list = entry.find("relationships");
    if (list == entry.end())
      return PathError(relationships_name, path, "missing key \"relationships\"");
    if (!list->is_array())
      return PathError(relationships_name, path + "/relationships",
                       "expected an array, got " + Describe(*list));
    SceneGraph& graph = parsed.graphs.scans[index->second].graph;
    for (std::size_t r = 0; r < list->size(); ++r) {
      auto edge = ParseRelationship((*list)[r], relationships_name,
                                    path + "/relationships/" + std::to_string(r),
                                    parsed.ids_of_scan[index->second], scan_id, objects_name);
      if (!edge.ok()) return edge.error();
      graph.relationships.push_back(std::move(*edge));
    }
  }
  return OkStatus();
}

}  // namespace

Expected<SceneGraphs> ParseSceneGraphs(const json& objects, std::string_view objects_name,
                                       const json& relationships,
                                       std::string_view relationships_name) {
  ParsedObjects parsed;
  if (Status st = ParseObjectsDocument(objects, objects_name, parsed); !st.ok()) return st.error();
  if (Status st =
          ParseRelationshipsDocument(relationships, relationships_name, objects_name, parsed);
      !st.ok()) {
    return st.error();
  }
  return std::move(parsed.graphs);
}

Expected<SceneGraphs> ReadSceneGraphs(const std::filesystem::path& objects_path,
                                      const std::filesystem::path& relationships_path) {
  const auto objects = ReadJsonFile(objects_path);
  if (!objects.ok()) return objects.error();
  const auto relationships = ReadJsonFile(relationships_path);
  if (!relationships.ok()) return relationships.error();
  return ParseSceneGraphs(*objects, objects_path.string(), *relationships,
                          relationships_path.string());
}

json ObjectsJson(const SceneGraphs& graphs) {
  json scans = json::array();
  for (const ScanGraph& scan : graphs.scans) {
    json objects = json::array();
    for (const SceneGraphNode& node : scan.graph.nodes) {
      objects.push_back({{"id", node.id}, {"label", node.label}});
    }
    scans.push_back({{"scan", scan.scan}, {"objects", std::move(objects)}});
  }
  return {{"scans", std::move(scans)}};
}

json RelationshipsJson(const SceneGraphs& graphs) {
  std::map<std::string, int> predicate_ids;
  for (const ScanGraph& scan : graphs.scans) {
    for (const auto& relation : scan.graph.relationships) predicate_ids[relation.predicate] = 0;
  }
  int next = 0;
  for (auto& [name, id] : predicate_ids) id = next++;
  json scans = json::array();
  for (const ScanGraph& scan : graphs.scans) {
    json relations = json::array();
    for (const auto& r : scan.graph.relationships) {
      relations.push_back({r.subject_id, r.object_id, predicate_ids[r.predicate], r.predicate});
    }
    scans.push_back({{"scan", scan.scan}, {"relationships", std::move(relations)}});
  }
  return {{"scans", std::move(scans)}};
}

Status WriteSceneGraphs(const std::filesystem::path& objects_path,
                        const std::filesystem::path& relationships_path,
                        const SceneGraphs& graphs) {
  if (Status s = WriteFileAtomically(objects_path, ObjectsJson(graphs).dump(1) + "\n"); !s.ok()) {
    return s;
  }
  return WriteFileAtomically(relationships_path, RelationshipsJson(graphs).dump(1) + "\n");
}

}  // namespace rio10
