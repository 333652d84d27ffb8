// The EthernetKRL channel configuration (kuka/EthernetKRL/HcJobs.xml), read with expat. The
// KR C4 loads this file with EKI_Init; kuka_sim loads the same file, so the port, the buffer
// limits and the element paths it serves are the ones the real controller is given. What the
// file must contain, and the EthernetKRL version it is written for: kuka/README.md.
//
// Element paths are EthernetKRL's: "Job" (an element), "Job/@id" (an attribute),
// "Job/Point/@q" (an attribute of a child). Configuration time only: everything allocates,
// nothing throws, every error names the file and the element (and the line for bad XML).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hybridcell::sim {

struct EkiElement {
  std::string tag;   // element path, e.g. "Job/Point/@q"
  std::string type;  // RECEIVE only: "INT", "REAL", "STRING", "BOOL"; empty otherwise
  int set_flag = 0;  // RECEIVE only: the $FLAG set when this element arrives; 0 = none
};

struct EkiConfig {
  std::string file;                 // the path it was read from (for messages)
  std::string external_type;        // CONFIGURATION/EXTERNAL/TYPE: "Client" = the host connects
  std::string ip;                   // CONFIGURATION/INTERNAL/IP (the controller's KLI address)
  std::uint16_t port = 0;           // CONFIGURATION/INTERNAL/PORT
  std::size_t buffering_limit = 0;  // INTERNAL/BUFFERING@Limit: values held per element path
  std::size_t buffsize_bytes = 0;   // INTERNAL/BUFFSIZE@Limit: bytes of one unread message
  int alive_flag = 0;               // INTERNAL/ALIVE@Set_Flag: $FLAG while connected; 0 = none
  std::vector<EkiElement> receive;  // RECEIVE/XML/ELEMENT (what the controller reads)
  std::vector<EkiElement> send;     // SEND/XML/ELEMENT (what the controller writes)

  bool receives(std::string_view tag) const;
  bool sends(std::string_view tag) const;
};

// Reads `path`. False with `*error` like "HcJobs.xml:14: mismatched tag" (not well-formed),
// "HcJobs.xml: ETHERNETKRL/CONFIGURATION/INTERNAL/PORT is missing" or
// "HcJobs.xml: INTERNAL/PORT '99999' is not a port 1..65535".
[[nodiscard]] bool load_eki_config(const std::string& path, EkiConfig* out, std::string* error);
// The same from text; `name` stands for the file in messages.
[[nodiscard]] bool parse_eki_config(std::string_view text, const std::string& name, EkiConfig* out,
                                    std::string* error);

// Every element and attribute path of one message, in document order, each once:
// "<Job id="1"><Point q="0"/></Job>" -> Job, Job/@id, Job/Point, Job/Point/@q.
[[nodiscard]] bool message_paths(std::string_view xml, std::vector<std::string>* out,
                                 std::string* error);

// The paths the shared codec (hw/motion_job.hpp) writes: a pick job with a part and points
// (host -> controller) and a status with a message (controller -> host). The codec is the
// truth, so a field added there shows up here without a list to keep in step.
std::vector<std::string> host_job_paths();
std::vector<std::string> host_status_paths();

// False with `*error` naming the first path the codec uses that `cfg` does not declare
// (jobs in RECEIVE, status in SEND): the controller would never see or send that field.
[[nodiscard]] bool check_codec_paths(const EkiConfig& cfg, std::string* error);

// The file shipped in kuka/EthernetKRL/.
const char* default_eki_config_file();

}  // namespace hybridcell::sim
