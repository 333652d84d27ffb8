// The only files the display server can send, loaded into memory once at start. A request path is
// looked up here by exact string; it is never joined to a directory, so no request reaches a file
// outside this table whatever it contains ("..", encoded slashes, absolute paths).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hybridcell::display::detail {

struct StaticFile {
  std::string content_type;
  std::string body;
};

// The mesh files of an assembly's parts (from model::Assembly: its source and each part's name
// and mesh_file), served byte for byte under /meshes/<file name>.
struct MeshFiles {
  struct Entry {
    std::string part_name;
    std::filesystem::path mesh_file;  // as the manifest wrote it, relative to the manifest's folder
  };
  std::filesystem::path manifest;  // every mesh must lie inside this file's folder
  std::vector<Entry> entries;      // may be empty (no meshes served)
};

class FileTable {
 public:
  // Throws std::runtime_error naming the file or part whose mesh is missing, too large, outside
  // the manifest's folder or has a file name that would need escaping in a URL.
  explicit FileTable(const std::filesystem::path& web_root, const MeshFiles& meshes = {});

  // nullptr for any path not in the table. `path` is the request target without the query.
  [[nodiscard]] const StaticFile* find(std::string_view path) const;
  [[nodiscard]] std::optional<std::string> mesh_url(std::string_view part_name) const;

 private:
  void add_meshes(const MeshFiles& meshes);

  std::map<std::string, StaticFile, std::less<>> files_;       // URL path -> file
  std::map<std::string, std::string, std::less<>> mesh_urls_;  // part name -> URL path
};

}  // namespace hybridcell::display::detail
