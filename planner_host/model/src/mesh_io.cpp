// The only translation unit that includes assimp.
#include "hybridcell/model/mesh.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

namespace hybridcell::model {

namespace {

// STL repeats each corner per triangle (assimp keeps them apart because their normals
// differ); the planner's contact-tolerance offset needs every corner shared by all faces around it.
Mesh weld(const Mesh& in) {
  Mesh out;
  std::map<std::array<double, 3>, std::uint32_t> index;
  std::vector<std::uint32_t> remap(in.vertices.size());
  for (std::size_t i = 0; i < in.vertices.size(); ++i) {
    const Eigen::Vector3d& v = in.vertices[i];
    const auto [it, inserted] =
        index.try_emplace({v.x(), v.y(), v.z()}, static_cast<std::uint32_t>(out.vertices.size()));
    if (inserted) out.vertices.push_back(v);
    remap[i] = it->second;
  }
  for (const Triangle& t : in.triangles) {
    const Triangle w = {remap[t[0]], remap[t[1]], remap[t[2]]};
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) out.triangles.push_back(w);
  }
  return out;
}

// assimp's text readers (OFF, OBJ, ASCII STL and PLY) take "nan" or "inf" for a number they
// cannot parse and carry on with a finite value, so a corrupt coordinate would load as a
// plausible mesh. A text file is therefore scanned for such tokens first (outside '#'
// comments); binary files hold IEEE values, which the finiteness check after import catches.
// Returns the error text, or "" when the file is binary or has no such token.
std::string non_finite_token(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[512];
  in.read(head, sizeof head);
  const std::streamsize got = in.gcount();
  for (std::streamsize i = 0; i < got; ++i) {
    if (head[i] == '\0') return "";  // binary
  }
  in.clear();
  in.seekg(0);
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    std::istringstream words(line.substr(0, line.find('#')));
    for (std::string w; words >> w;) {
      std::string t;
      for (const char c : w) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.erase(0, 1);
      if (t.rfind("nan", 0) == 0 || t == "inf" || t == "infinity") {
        std::string message = path;
        message.append(": line ").append(std::to_string(n)).append(": '").append(w);
        return message.append("' is not a finite coordinate");
      }
    }
  }
  return "";
}

}  // namespace

bool load_mesh(const std::string& path, double unit_scale, Mesh* out, std::string* error) {
  if (!(unit_scale > 0) || !std::isfinite(unit_scale)) {
    *error = path + ": unit scale must be a positive number";
    return false;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    *error = path + ": no such mesh file";
    return false;
  }
  if (std::string bad = non_finite_token(path); !bad.empty()) {
    *error = std::move(bad);
    return false;
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    *error = path + ": cannot read mesh (" + importer.GetErrorString() + ")";
    return false;
  }
  Mesh mesh;
  // Node transforms matter for OBJ/COLLADA files with a hierarchy; STL has one identity node.
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node,
                                                                     const aiMatrix4x4& parent) {
    const aiMatrix4x4 world = parent * node->mTransformation;
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const aiMesh* m = scene->mMeshes[node->mMeshes[i]];
      const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        const aiVector3D p = world * m->mVertices[v];
        mesh.vertices.emplace_back(unit_scale * static_cast<double>(p.x),
                                   unit_scale * static_cast<double>(p.y),
                                   unit_scale * static_cast<double>(p.z));
      }
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        const aiFace& face = m->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines carry no surface
        mesh.triangles.push_back(
            {offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]});
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], world);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      *error = path + ": vertex " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  mesh = weld(mesh);
  if (mesh.triangles.empty() || !(area_of(mesh) > 0)) {
    *error = path + ": mesh has no triangles with area";
    return false;
  }
  *out = std::move(mesh);
  return true;
}

}  // namespace hybridcell::model
