// A strict parser for the small XML subset of the motion channel: elements with quoted
// attributes, one level of empty child elements, the five predefined entities. Anything else
// (comments, CDATA, processing instructions, text content) is rejected with a message.
#include <cctype>
#include <charconv>
#include <cmath>
#include <utility>

#include "hybridcell/hw/motion_job.hpp"

namespace hybridcell::hw {
namespace {

constexpr std::size_t kMaxAttributes = 16;

struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attrs;
  std::vector<Element> children;

  const std::string* attr(std::string_view key) const {
    for (const auto& [k, v] : attrs) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

class Reader {
 public:
  explicit Reader(std::string_view t) : t_(t) {}

  void skip_ws() {
    while (pos_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[pos_])) != 0) ++pos_;
  }
  bool eat(char c) {
    skip_ws();
    if (pos_ < t_.size() && t_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool at_end() {
    skip_ws();
    return pos_ >= t_.size();
  }
  bool name(std::string* out) {
    skip_ws();
    const std::size_t start = pos_;
    while (pos_ < t_.size() &&
           (std::isalnum(static_cast<unsigned char>(t_[pos_])) != 0 || t_[pos_] == '_')) {
      ++pos_;
    }
    *out = std::string(t_.substr(start, pos_ - start));
    return !out->empty();
  }
  bool quoted(std::string* out, std::string* error) {
    if (!eat('"')) return fail(error, "expected '\"' to open an attribute value");
    out->clear();
    while (pos_ < t_.size() && t_[pos_] != '"') {
      const char c = t_[pos_];
      if (c == '<') return fail(error, "'<' inside an attribute value");
      if (c == '&') {
        static constexpr std::pair<std::string_view, char> kEntities[] = {
            {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
        bool matched = false;
        for (const auto& [ent, ch] : kEntities) {
          if (t_.substr(pos_, ent.size()) == ent) {
            out->push_back(ch);
            pos_ += ent.size();
            matched = true;
            break;
          }
        }
        if (!matched) return fail(error, "unknown entity in an attribute value");
        continue;
      }
      out->push_back(c);
      ++pos_;
    }
    if (pos_ >= t_.size()) return fail(error, "unterminated attribute value");
    ++pos_;
    return true;
  }
  // Recursive for the one level of children the grammar has; deeper nesting is refused below.
  bool element(Element* e, int depth, std::string* error) {  // NOLINT(misc-no-recursion)
    if (!eat('<')) return fail(error, "expected '<'");
    if (!name(&e->name)) return fail(error, "expected an element name after '<'");
    for (;;) {
      if (eat('/')) {
        if (!eat('>')) return fail(error, "expected '>' after '/'");
        return true;
      }
      if (eat('>')) break;
      std::string key;
      if (!name(&key)) return fail(error, "expected an attribute name in <" + e->name + ">");
      if (!eat('=')) return fail(error, "expected '=' after attribute " + key);
      std::string value;
      if (!quoted(&value, error)) return false;
      if (e->attrs.size() >= kMaxAttributes) return fail(error, "too many attributes");
      e->attrs.emplace_back(std::move(key), std::move(value));
    }
    for (;;) {
      skip_ws();
      if (t_.substr(pos_, 2) == "</") {
        pos_ += 2;
        std::string closing;
        if (!name(&closing) || closing != e->name || !eat('>')) {
          return fail(error, "expected </" + e->name + ">");
        }
        return true;
      }
      if (depth >= 1) return fail(error, "elements nest at most one level");
      if (e->children.size() >= kMaxWaypoints) return fail(error, "too many child elements");
      Element child;
      if (!element(&child, depth + 1, error)) return false;
      e->children.push_back(std::move(child));
    }
  }

  static bool fail(std::string* error, std::string msg) {
    *error = std::move(msg);
    return false;
  }

 private:
  std::string_view t_;
  std::size_t pos_ = 0;
};

bool parse_u32(const std::string* s, std::uint32_t* out) {
  if (s == nullptr || s->empty()) return false;
  const auto [p, ec] = std::from_chars(s->data(), s->data() + s->size(), *out);
  return ec == std::errc() && p == s->data() + s->size();
}

bool parse_double(std::string_view s, double* out) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(*out);
}

// "a b c" -> joints; false if empty, too many, or not finite numbers.
bool parse_joints(const std::string* s, JointArray* q, std::uint8_t* count) {
  if (s == nullptr) return false;
  std::size_t n = 0;
  std::size_t i = 0;
  while (i < s->size()) {
    while (i < s->size() && (*s)[i] == ' ') ++i;
    if (i >= s->size()) break;
    std::size_t j = i;
    while (j < s->size() && (*s)[j] != ' ') ++j;
    if (n >= q->size() || !parse_double(std::string_view(*s).substr(i, j - i), &(*q)[n])) {
      return false;
    }
    ++n;
    i = j;
  }
  *count = static_cast<std::uint8_t>(n);
  return n > 0;
}

// Shortest text that parses back to exactly `v` (at most 24 characters). A fixed "%.6f" both
// cut large values short and wrote small speeds as "0.0000", which the receiver refuses.
std::string number_text(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

std::string joints_text(const JointArray& q, std::uint8_t count) {
  std::string out;
  for (std::uint8_t i = 0; i < count; ++i) {
    if (i > 0) out += ' ';
    out += number_text(q[i]);
  }
  return out;
}

std::string escaped(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\n':
        out += ' ';
        break;
      default:
        out += c;
    }
  }
  return out;
}

bool job_from(const Element& e, MotionJob* job, std::string* error) {
  if (!parse_u32(e.attr("id"), &job->id)) return Reader::fail(error, "Job needs a numeric id");
  const std::string* type = e.attr("type");
  if (type == nullptr) return Reader::fail(error, "Job needs a type");
  static constexpr std::pair<std::string_view, JobType> kTypes[] = {{"move", JobType::kMove},
                                                                    {"pick", JobType::kPick},
                                                                    {"place", JobType::kPlace},
                                                                    {"abort", JobType::kAbort}};
  bool known = false;
  for (const auto& [n, t] : kTypes) {
    if (*type == n) {
      job->type = t;
      known = true;
    }
  }
  if (!known) return Reader::fail(error, "unknown Job type '" + *type + "'");
  const std::string* part = e.attr("part");
  // An abort names no part (encode_job writes none): ignored, so a round trip keeps the job.
  job->part = part != nullptr && job->type != JobType::kAbort ? *part : std::string();
  job->points.clear();
  job->joint_count = 0;
  for (const Element& c : e.children) {
    if (c.name != "Point") return Reader::fail(error, "Job children must be <Point>");
    Waypoint w;
    std::uint8_t n = 0;
    if (!parse_joints(c.attr("q"), &w.q, &n)) {
      return Reader::fail(error, "Point q must be 1..7 finite joint values in rad");
    }
    if (job->joint_count != 0 && n != job->joint_count) {
      return Reader::fail(error, "all Points of a Job need the same number of joints");
    }
    job->joint_count = n;
    const std::string* sp = c.attr("speed");
    if (sp == nullptr || !parse_double(*sp, &w.speed) || !(w.speed > 0.0) || w.speed > 1.0) {
      return Reader::fail(error, "Point speed must be a fraction in (0, 1]");
    }
    job->points.push_back(w);
  }
  // n: the point count, which EthernetKRL needs to split its per-path value memory into jobs
  // (kuka/README.md). Optional on input; when given it must match.
  if (const std::string* n = e.attr("n"); n != nullptr) {
    std::uint32_t count = 0;
    if (!parse_u32(n, &count) || count != job->points.size()) {
      return Reader::fail(
          error, "Job n=\"" + *n + "\" but " + std::to_string(job->points.size()) + " Points");
    }
  }
  if (job->type != JobType::kAbort && job->points.empty()) {
    return Reader::fail(error, "a move/pick/place Job needs at least one Point");
  }
  if ((job->type == JobType::kPick || job->type == JobType::kPlace) && job->part.empty()) {
    return Reader::fail(error, "pick/place Job needs a part");
  }
  return true;
}

bool status_from(const Element& e, MotionStatus* st, std::string* error) {
  if (!parse_u32(e.attr("job"), &st->job_id)) return Reader::fail(error, "Status needs job");
  const std::string* state = e.attr("state");
  bool known = false;
  for (auto s : {JobState::kQueued, JobState::kRunning, JobState::kDone, JobState::kAborted,
                 JobState::kRejected}) {
    if (state != nullptr && *state == to_string(s)) {
      st->state = s;
      known = true;
    }
  }
  if (!known) return Reader::fail(error, "Status has an unknown state");
  const std::string* g = e.attr("gripper");
  st->gripper_closed = g != nullptr && *g == "closed";
  if (!parse_joints(e.attr("q"), &st->q, &st->joint_count)) {
    return Reader::fail(error, "Status q must be 1..7 joint values");
  }
  const std::string* msg = e.attr("msg");
  st->message = msg != nullptr ? *msg : std::string();
  return true;
}

}  // namespace

const char* to_string(JobType t) {
  switch (t) {
    case JobType::kMove:
      return "move";
    case JobType::kPick:
      return "pick";
    case JobType::kPlace:
      return "place";
    case JobType::kAbort:
      return "abort";
  }
  return "?";
}

const char* to_string(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kDone:
      return "done";
    case JobState::kAborted:
      return "aborted";
    case JobState::kRejected:
      return "rejected";
  }
  return "?";
}

std::string encode_job(const MotionJob& job) {
  std::string out =
      "<Job id=\"" + std::to_string(job.id) + "\" type=\"" + to_string(job.type) + "\"";
  // Every move/pick/place carries part and n, an abort neither: EthernetKRL stores each
  // attribute path in its own FIFO, so an attribute some jobs lack would shift the values of
  // the ones after it (kuka/README.md).
  if (job.type != JobType::kAbort) out += " part=\"" + escaped(job.part) + "\"";
  if (job.points.empty()) return out + "/>";
  out += " n=\"" + std::to_string(job.points.size()) + "\">";
  for (const Waypoint& w : job.points) {
    out += "<Point q=\"" + joints_text(w.q, job.joint_count) + "\" speed=\"" +
           number_text(w.speed) + "\"/>";
  }
  return out + "</Job>";
}

std::string encode_status(const MotionStatus& s) {
  return "<Status job=\"" + std::to_string(s.job_id) + "\" state=\"" + to_string(s.state) +
         "\" gripper=\"" + (s.gripper_closed ? "closed" : "open") + "\" q=\"" +
         joints_text(s.q, s.joint_count) + "\" msg=\"" + escaped(s.message) + "\"/>";
}

std::size_t message_length(std::string_view buf) {
  int depth = 0;
  bool seen_element = false;
  char quote = 0;
  for (std::size_t i = 0; i < buf.size(); ++i) {
    const char c = buf[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '\n') return i;
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '<') {
      const bool closing = i + 1 < buf.size() && buf[i + 1] == '/';
      depth += closing ? -1 : 1;
      seen_element = true;
    } else if (c == '>' && i > 0 && buf[i - 1] == '/') {
      --depth;  // a self-closing element opened and closed
    }
    if (c == '>' && seen_element && depth <= 0) return i + 1;
  }
  return std::string_view::npos;
}

MessageKind parse_message(std::string_view text, MotionJob* job, MotionStatus* status,
                          FaultRequest* fault, std::string* error) {
  if (text.size() > kMaxMessageBytes) {
    *error = "message longer than " + std::to_string(kMaxMessageBytes) + " bytes";
    return MessageKind::kInvalid;
  }
  Reader r(text);
  Element e;
  if (!r.element(&e, 0, error)) return MessageKind::kInvalid;
  if (!r.at_end()) {
    *error = "trailing text after the element";
    return MessageKind::kInvalid;
  }
  if (e.name == "Job") return job_from(e, job, error) ? MessageKind::kJob : MessageKind::kInvalid;
  if (e.name == "Status") {
    return status_from(e, status, error) ? MessageKind::kStatus : MessageKind::kInvalid;
  }
  if (e.name == "Fault") {
    const std::string* kind = e.attr("kind");
    if (kind == nullptr) {
      *error = "Fault needs a kind";
      return MessageKind::kInvalid;
    }
    fault->kind = *kind;
    fault->ms = 0;
    if (e.attr("ms") != nullptr && !parse_u32(e.attr("ms"), &fault->ms)) {
      *error = "Fault ms must be a number";
      return MessageKind::kInvalid;
    }
    return MessageKind::kFault;
  }
  *error = "unknown element <" + e.name + ">";
  return MessageKind::kInvalid;
}

}  // namespace hybridcell::hw
