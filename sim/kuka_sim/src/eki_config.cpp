// expat is a streaming parser: the handlers below flatten the document into one record per
// element (its path from the root, its attributes, its text), and the config is read from that.
#include "hybridcell/sim/eki_config.hpp"

#include <expat.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <memory>
#include <sstream>
#include <utility>

#include "hybridcell/hw/motion_job.hpp"

namespace hybridcell::sim {
namespace {

struct Record {
  std::string path;  // "ETHERNETKRL/CONFIGURATION/INTERNAL/PORT"
  std::vector<std::pair<std::string, std::string>> attrs;
  std::string text;
};

struct Flattener {
  std::vector<std::string> stack;
  std::vector<Record> records;
  std::vector<std::size_t> open;  // index into records of each open element

  static void on_start(void* self, const XML_Char* name, const XML_Char** atts) {
    auto* f = static_cast<Flattener*>(self);
    f->stack.emplace_back(name);
    Record r;
    for (const std::string& s : f->stack) r.path += (r.path.empty() ? "" : "/") + s;
    for (int i = 0; atts[i] != nullptr; i += 2) r.attrs.emplace_back(atts[i], atts[i + 1]);
    f->open.push_back(f->records.size());
    f->records.push_back(std::move(r));
  }
  static void on_end(void* self, const XML_Char* /*name*/) {
    auto* f = static_cast<Flattener*>(self);
    f->stack.pop_back();
    f->open.pop_back();
  }
  static void on_text(void* self, const XML_Char* s, int len) {
    auto* f = static_cast<Flattener*>(self);
    if (!f->open.empty()) f->records[f->open.back()].text.append(s, static_cast<std::size_t>(len));
  }
};

bool flatten(std::string_view text, const std::string& name, std::vector<Record>* out,
             std::string* error) {
  std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> p(XML_ParserCreate(nullptr),
                                                                 &XML_ParserFree);
  if (!p) {
    *error = name + ": cannot create an XML parser";
    return false;
  }
  Flattener f;
  XML_SetUserData(p.get(), &f);
  XML_SetElementHandler(p.get(), &Flattener::on_start, &Flattener::on_end);
  XML_SetCharacterDataHandler(p.get(), &Flattener::on_text);
  if (XML_Parse(p.get(), text.data(), static_cast<int>(text.size()), XML_TRUE) != XML_STATUS_OK) {
    *error = name + ":" + std::to_string(XML_GetCurrentLineNumber(p.get())) + ": " +
             XML_ErrorString(XML_GetErrorCode(p.get()));
    return false;
  }
  *out = std::move(f.records);
  return true;
}

std::string trimmed(std::string s) {
  const auto not_space = [](unsigned char c) { return std::isspace(c) == 0; };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

const Record* find(const std::vector<Record>& rs, std::string_view path) {
  for (const Record& r : rs) {
    if (r.path == path) return &r;
  }
  return nullptr;
}

const std::string* attr(const Record& r, std::string_view key) {
  for (const auto& [k, v] : r.attrs) {
    if (k == key) return &v;
  }
  return nullptr;
}

bool parse_count(const std::string& s, std::size_t lo, std::size_t hi, std::size_t* out) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && p == s.data() + s.size() && *out >= lo && *out <= hi;
}

constexpr std::string_view kRoot = "ETHERNETKRL";
constexpr std::string_view kInternal = "ETHERNETKRL/CONFIGURATION/INTERNAL";

}  // namespace

bool EkiConfig::receives(std::string_view tag) const {
  return std::any_of(receive.begin(), receive.end(),
                     [&](const EkiElement& e) { return e.tag == tag; });
}
bool EkiConfig::sends(std::string_view tag) const {
  return std::any_of(send.begin(), send.end(), [&](const EkiElement& e) { return e.tag == tag; });
}

bool parse_eki_config(std::string_view text, const std::string& name, EkiConfig* out,
                      std::string* error) {
  std::vector<Record> rs;
  if (!flatten(text, name, &rs, error)) return false;
  if (rs.empty() || rs.front().path != kRoot) {
    *error = name + ": the root element must be <ETHERNETKRL>";
    return false;
  }
  const auto required = [&](const std::string& path) -> const Record* {
    const Record* r = find(rs, path);
    if (r == nullptr) *error = name + ": " + path + " is missing";
    return r;
  };
  const auto limit = [&](const std::string& path, std::size_t lo, std::size_t hi, std::size_t* v) {
    const Record* r = required(path);
    if (r == nullptr) return false;
    const std::string* l = attr(*r, "Limit");
    if (l == nullptr || !parse_count(*l, lo, hi, v)) {
      *error = name + ": " + path + " needs Limit=\"" + std::to_string(lo) + ".." +
               std::to_string(hi) + "\", got '" + (l != nullptr ? *l : "") + "'";
      return false;
    }
    return true;
  };
  EkiConfig c;
  c.file = name;
  const Record* type = required("ETHERNETKRL/CONFIGURATION/EXTERNAL/TYPE");
  const Record* ip = required(std::string(kInternal) + "/IP");
  const Record* port = required(std::string(kInternal) + "/PORT");
  if (type == nullptr || ip == nullptr || port == nullptr) return false;
  c.external_type = trimmed(type->text);
  c.ip = trimmed(ip->text);
  std::size_t port_value = 0;
  if (!parse_count(trimmed(port->text), 1, 65535, &port_value)) {
    *error = name + ": INTERNAL/PORT '" + trimmed(port->text) + "' is not a port 1..65535";
    return false;
  }
  c.port = static_cast<std::uint16_t>(port_value);
  // EthernetKRL's own ranges for the two limits (KUKA.EthernetKRL 2.2 manual, "Configuration").
  if (!limit(std::string(kInternal) + "/BUFFERING", 1, 512, &c.buffering_limit) ||
      !limit(std::string(kInternal) + "/BUFFSIZE", 1, 65534, &c.buffsize_bytes)) {
    return false;
  }
  for (const Record& r : rs) {
    const bool rx = r.path == "ETHERNETKRL/RECEIVE/XML/ELEMENT";
    if (!rx && r.path != "ETHERNETKRL/SEND/XML/ELEMENT") continue;
    const std::string* tag = attr(r, "Tag");
    if (tag == nullptr || tag->empty()) {
      *error = name + ": " + r.path + " without a Tag";
      return false;
    }
    const std::string* t = attr(r, "Type");
    std::size_t flag = 0;
    if (const std::string* f = attr(r, "Set_Flag");
        f != nullptr && !parse_count(*f, 1, 1024, &flag)) {
      *error = name + ": " + r.path + " Tag=\"" + *tag + "\" Set_Flag '" + *f + "' is not 1..1024";
      return false;
    }
    (rx ? c.receive : c.send)
        .push_back({*tag, t != nullptr ? *t : std::string(), static_cast<int>(flag)});
  }
  if (const Record* alive = find(rs, std::string(kInternal) + "/ALIVE"); alive != nullptr) {
    std::size_t flag = 0;
    const std::string* f = attr(*alive, "Set_Flag");
    if (f != nullptr && !parse_count(*f, 1, 1024, &flag)) {
      *error = name + ": INTERNAL/ALIVE Set_Flag '" + *f + "' is not 1..1024";
      return false;
    }
    c.alive_flag = static_cast<int>(flag);
  }
  if (c.receive.empty() || c.send.empty()) {
    *error = name + ": RECEIVE/XML and SEND/XML each need at least one ELEMENT";
    return false;
  }
  *out = std::move(c);
  return true;
}

bool load_eki_config(const std::string& path, EkiConfig* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open the EthernetKRL configuration";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_eki_config(text.str(), path, out, error);
}

bool message_paths(std::string_view xml, std::vector<std::string>* out, std::string* error) {
  std::vector<Record> rs;
  if (!flatten(xml, "message", &rs, error)) return false;
  out->clear();
  const auto add = [&](std::string p) {
    if (std::find(out->begin(), out->end(), p) == out->end()) out->push_back(std::move(p));
  };
  for (const Record& r : rs) {
    add(r.path);
    for (const auto& kv : r.attrs) add(r.path + "/@" + kv.first);
  }
  return true;
}

std::vector<std::string> host_job_paths() {
  hw::MotionJob job;
  job.id = 1;
  job.type = hw::JobType::kPick;
  job.part = "PART";
  job.joint_count = 6;
  job.points.push_back(hw::Waypoint{{}, 0.5});
  std::vector<std::string> paths;
  std::string error;
  (void)message_paths(hw::encode_job(job), &paths, &error);  // the codec writes well-formed XML
  return paths;
}

std::vector<std::string> host_status_paths() {
  hw::MotionStatus st;
  st.job_id = 1;
  st.joint_count = 6;
  st.message = "why";
  std::vector<std::string> paths;
  std::string error;
  (void)message_paths(hw::encode_status(st), &paths, &error);
  return paths;
}

bool check_codec_paths(const EkiConfig& cfg, std::string* error) {
  // Only attribute paths carry values; the elements themselves are implied by them.
  const auto valued = [](const std::string& p) { return p.find("/@") != std::string::npos; };
  for (const std::string& p : host_job_paths()) {
    if (valued(p) && !cfg.receives(p)) {
      *error = cfg.file + ": the host sends " + p + " but RECEIVE/XML declares no ELEMENT for it";
      return false;
    }
  }
  for (const std::string& p : host_status_paths()) {
    if (valued(p) && !cfg.sends(p)) {
      *error = cfg.file + ": the host reads " + p + " but SEND/XML declares no ELEMENT for it";
      return false;
    }
  }
  return true;
}

const char* default_eki_config_file() { return HC_KUKA_SIM_EKI_FILE; }

}  // namespace hybridcell::sim
