#include "file_table.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hybridcell::display::detail {
namespace {

constexpr std::size_t kMaxFileBytes = 16u * 1024u * 1024u;  // the bundle is ~0.7 MB, a mesh < 1 MB

std::string read_file(const std::filesystem::path& path, std::string_view what) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec)
    throw std::runtime_error("display: cannot read " + std::string(what) + " " + path.string() +
                             ": " + ec.message());
  if (size > kMaxFileBytes)
    throw std::runtime_error("display: " + std::string(what) + " " + path.string() +
                             " is larger than 16 MiB");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  if (!in && !in.eof())
    throw std::runtime_error("display: cannot read " + std::string(what) + " " + path.string());
  return std::move(out).str();
}

// Mesh URLs use the file name only; anything but [a-z0-9_.-] is refused so a URL never needs
// escaping.
bool plain_file_name(std::string_view name) {
  if (name.empty() || name.front() == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

FileTable::FileTable(const std::filesystem::path& web_root, const MeshFiles& meshes) {
  const StaticFile page{"text/html; charset=utf-8", read_file(web_root / "index.html", "web page")};
  files_["/"] = page;
  files_["/index.html"] = page;
  files_["/app.js"] = {"text/javascript; charset=utf-8",
                       read_file(web_root / "app.js", "web bundle")};
  files_["/app.css"] = {"text/css; charset=utf-8",
                        read_file(web_root / "app.css", "web style sheet")};
  add_meshes(meshes);
}

void FileTable::add_meshes(const MeshFiles& meshes) {
  if (meshes.entries.empty()) return;
  const auto dir = std::filesystem::weakly_canonical(meshes.manifest).parent_path();
  for (const auto& p : meshes.entries) {
    const auto& name = p.part_name;
    const auto mesh = std::filesystem::weakly_canonical(dir / p.mesh_file);
    const auto rel = mesh.lexically_relative(dir);
    if (rel.empty() || *rel.begin() == "..") {
      throw std::runtime_error("display: manifest part \"" + name + "\": mesh " + mesh.string() +
                               " lies outside " + dir.string());
    }
    const auto file = mesh.filename().string();
    if (!plain_file_name(file)) {
      throw std::runtime_error("display: manifest part \"" + name + "\": mesh file name \"" + file +
                               "\" has characters other than letters, digits, _ - .");
    }
    const std::string url = "/meshes/" + file;
    if (!files_.contains(url)) files_[url] = {"model/stl", read_file(mesh, "mesh")};
    mesh_urls_[name] = url;
  }
}

const StaticFile* FileTable::find(std::string_view path) const {
  const auto it = files_.find(path);
  return it == files_.end() ? nullptr : &it->second;
}

std::optional<std::string> FileTable::mesh_url(std::string_view part_name) const {
  const auto it = mesh_urls_.find(part_name);
  if (it == mesh_urls_.end()) return std::nullopt;
  return it->second;
}

}  // namespace hybridcell::display::detail
