#include "demo_common.hpp"

#include <cstdio>
#include <cstdlib>
#include <random>

namespace hybridcell::protocol::tools {

HumanSpheres sample_spheres(int humans, int spheres, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-2.0F, 2.0F);
  std::uniform_real_distribution<float> rad(0.05F, 0.2F);
  HumanSpheres m;
  m.human_count = static_cast<std::uint8_t>(humans);
  for (int h = 0; h < humans; ++h) {
    Human& hu = m.humans[static_cast<std::size_t>(h)];
    hu.id = static_cast<std::uint16_t>(100 + h);
    hu.state = TrackingState::kTracked;
    hu.sphere_count = static_cast<std::uint8_t>(spheres);
    for (int s = 0; s < spheres; ++s) {
      Sphere& sp = hu.spheres[static_cast<std::size_t>(s)];
      sp.x = pos(rng);
      sp.y = pos(rng);
      sp.z = pos(rng) * 0.5F + 1.0F;
      sp.radius = rad(rng);
      sp.quality = 200;
    }
  }
  return m;
}

std::string arg(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (name == argv[i]) return argv[i + 1];
  }
  return fallback;
}

long arg_long(int argc, char** argv, const std::string& name, long fallback) {
  const std::string v = arg(argc, argv, name, "");
  if (v.empty()) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0') {
    std::fprintf(stderr, "error: %s expects an integer, got '%s'\n", name.c_str(), v.c_str());
    std::exit(2);
  }
  return n;
}

bool has_flag(int argc, char** argv, const std::string& name) {
  for (int i = 1; i < argc; ++i) {
    if (name == argv[i]) return true;
  }
  return false;
}

std::string unknown_option(int argc, char** argv, std::initializer_list<const char*> valued,
                           std::initializer_list<const char*> flags) {
  const auto in = [](std::initializer_list<const char*> names, const std::string& a) {
    for (const char* n : names) {
      if (a == n) return true;
    }
    return false;
  };
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (in(flags, a)) continue;
    if (!in(valued, a) || i + 1 >= argc) return a;
    ++i;
  }
  return "";
}

}  // namespace hybridcell::protocol::tools
