#include "core/authoring/project_file.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "core/sim/sensor_model.h"
#include "core/util/atomic_file.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/json_text.h"
#include "core/util/message_text.h"

#ifndef VANTAGE_DEFAULT_DATA_DIR
#define VANTAGE_DEFAULT_DATA_DIR ""
#endif

namespace vantage {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

// A project file is a few hundred bytes; anything this big is not one.
constexpr size_t kMaxProjectBytes = size_t{1} << 20;

std::string numberOf(const json& v) {
  if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
  if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
  std::string text = numberText(v.get<double>());
  if (text.find_first_of(".e") == std::string::npos) text += ".0";  // 2.0, not 2
  return text;
}

// Collects "pointer: message" lines (RFC 6901 pointers into the document).
class Reader {
 public:
  void fail(const std::string& pointer, const std::string& message) {
    problems_.push_back(pointer.empty() ? message : pointer + ": " + message);
  }
  bool ok() const { return problems_.empty(); }
  const std::vector<std::string>& problems() const { return problems_; }

  // The member `key` of obj (at ptr), or nullptr; a missing required one is reported.
  const json* member(const json& obj, const std::string& ptr, const char* key, bool required) {
    const auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) fail(ptr + "/" + key, "missing");
      return nullptr;
    }
    return &*it;
  }

  const json* object(const json& obj, const std::string& ptr, const char* key, bool required) {
    const json* v = member(obj, ptr, key, required);
    if (v && !v->is_object()) {
      fail(ptr + "/" + key, std::string("expected an object, got ") + jsonTypeName(*v));
      return nullptr;
    }
    return v;
  }

  // A string member; allowEmpty false refuses "".
  void text(const json& obj, const std::string& ptr, const char* key, bool required,
            bool allowEmpty, std::string& out) {
    const json* v = member(obj, ptr, key, required);
    if (!v) return;
    if (!v->is_string()) {
      fail(ptr + "/" + key, std::string("expected a string, got ") + jsonTypeName(*v));
    } else if (!allowEmpty && v->get_ref<const std::string&>().empty()) {
      fail(ptr + "/" + key, "expected a non-empty string");
    } else {
      out = v->get<std::string>();
    }
  }

  void unsignedInteger(const json& obj, const std::string& ptr, const char* key, uint64_t& out) {
    const json* v = member(obj, ptr, key, false);
    if (!v) return;
    if (v->is_number_unsigned()) {
      out = v->get<uint64_t>();
    } else if (v->is_number_integer()) {  // negative
      fail(ptr + "/" + key, "expected an unsigned integer, got " + numberOf(*v));
    } else if (v->is_number()) {
      fail(ptr + "/" + key, "expected an unsigned integer, got " + numberOf(*v));
    } else {
      fail(ptr + "/" + key, std::string("expected an unsigned integer, got ") + jsonTypeName(*v));
    }
  }

  // An integer in [lo, hi]; 2.0 is the integer 2, as in JSON Schema.
  std::optional<int64_t> integer(const json& v, const std::string& ptr, int64_t lo, int64_t hi) {
    const bool integral = v.is_number_integer() ||  // nlohmann counts unsigned as integer too
                          (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
    if (!integral) {
      fail(ptr, std::string("expected an integer, got ") +
                    (v.is_number() ? numberOf(v) : std::string(jsonTypeName(v))));
      return std::nullopt;
    }
    bool tooBig = false;
    int64_t i = 0;
    if (v.is_number_unsigned()) {
      tooBig = v.get<uint64_t>() > static_cast<uint64_t>(hi > 0 ? hi : 0);
      if (!tooBig) i = v.get<int64_t>();
    } else if (v.is_number_integer()) {
      i = v.get<int64_t>();
    } else {
      const double d = v.get<double>();
      tooBig = !(std::fabs(d) < 9.2e18);
      if (!tooBig) i = static_cast<int64_t>(d);
    }
    if (tooBig || i < lo || i > hi) {
      fail(ptr, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                    ", got " + numberOf(v));
      return std::nullopt;
    }
    return i;
  }

  // A finite number member; positive requires > 0.
  void number(const json& obj, const std::string& ptr, const char* key, bool positive,
              double& out) {
    const json* v = member(obj, ptr, key, false);
    if (!v) return;
    if (!v->is_number()) {
      fail(ptr + "/" + key, std::string("expected a number, got ") + jsonTypeName(*v));
      return;
    }
    const double d = v->get<double>();
    if (!std::isfinite(d)) {
      fail(ptr + "/" + key, "expected a finite number");
    } else if (positive && !(d > 0)) {
      fail(ptr + "/" + key, "expected a number above 0, got " + numberOf(*v));
    } else {
      out = d;
    }
  }

 private:
  std::vector<std::string> problems_;
};

const char* kindName(SourceKind kind) {
  switch (kind) {
    case SourceKind::kSimulator:
      return "simulator";
    case SourceKind::kRecording:
      return "recording";
    case SourceKind::kLive:
      return "live";
  }
  return "simulator";
}

// `used`: the simulator is the source. Its panorama may be empty only when it is not (a spot
// made on a recording or a live camera has none).
void readSimulator(Reader& r, const json& source, bool used, SimulatorSettings& s) {
  const std::string ptr = "/source/simulator";
  const json* sim = r.object(source, "/source", "simulator", false);
  if (!sim) return;
  r.text(*sim, ptr, "panorama", false, !used, s.panorama);
  if (const json* v = r.member(*sim, ptr, "sensor_profile", false)) {
    const std::vector<std::string> names = sensorProfileNames();
    if (!v->is_string()) {
      r.fail(ptr + "/sensor_profile", std::string("expected a string, got ") + jsonTypeName(*v));
    } else if (std::find(names.begin(), names.end(), v->get<std::string>()) == names.end()) {
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "\"" : ", \"") + n + "\"";
      r.fail(ptr + "/sensor_profile", "unknown sensor profile " + inQuotes(v->get<std::string>()) +
                                          " (known: " + known + ")");
    } else {
      s.sensorProfile = v->get<std::string>();
    }
  }
  r.unsignedInteger(*sim, ptr, "seed", s.seed);
  r.number(*sim, ptr, "duration_s", true, s.durationSec);
  r.number(*sim, ptr, "fps", true, s.fps);
  r.number(*sim, ptr, "initial_azimuth_deg", false, s.initialAzimuthDeg);
  r.number(*sim, ptr, "hold_s", false, s.holdSec);
  if (s.holdSec < 0) r.fail(ptr + "/hold_s", "expected a number >= 0");
  r.number(*sim, ptr, "tilt_error_deg", false, s.tiltErrorDeg);
  if (s.tiltErrorDeg > 30) r.fail(ptr + "/tilt_error_deg", "expected at most 30 deg");
  if (const json* v = r.member(*sim, ptr, "manual_head", false)) {
    if (!v->is_boolean())
      r.fail(ptr + "/manual_head", std::string("expected true or false, got ") + jsonTypeName(*v));
    else
      s.manualHead = v->get<bool>();
  }
}

void readLive(Reader& r, const json& source, LiveSourceOptions& live) {
  const std::string ptr = "/source/live";
  const json* l = r.object(source, "/source", "live", false);
  if (!l) return;
  if (const json* v = r.member(*l, ptr, "camera", false)) {
    if (v->is_number()) {  // a device index written as a number
      if (const auto i = r.integer(*v, ptr + "/camera", 0, std::numeric_limits<int>::max())) {
        live.camera = std::to_string(*i);
      }
    } else if (!v->is_string()) {
      r.fail(ptr + "/camera",
             std::string("expected a device index or a path/URL string, got ") + jsonTypeName(*v));
    } else if (v->get_ref<const std::string&>().empty()) {
      r.fail(ptr + "/camera", "expected a device index or a path/URL, got an empty string");
    } else {
      live.camera = v->get<std::string>();
    }
  }
  if (const json* v = r.member(*l, ptr, "udp_port", false)) {
    if (const auto port = r.integer(*v, ptr + "/udp_port", 0, 65535)) {
      live.udpPort = static_cast<int>(*port);
    }
  }
  std::string address = live.bindAddress;
  r.text(*l, ptr, "bind_address", false, false, address);
  in_addr parsed{};
  if (::inet_pton(AF_INET, address.c_str(), &parsed) != 1) {
    r.fail(
        ptr + "/bind_address",
        "expected an IPv4 address such as \"127.0.0.1\" or \"0.0.0.0\", got " + inQuotes(address));
  } else {
    live.bindAddress = address;
  }
}

void readSource(Reader& r, const json& doc, SourceSettings& source) {
  const json* s = r.object(doc, "", "source", true);
  if (!s) return;
  if (const json* kind = r.member(*s, "/source", "kind", true)) {
    if (!kind->is_string()) {
      r.fail("/source/kind", std::string("expected a string, got ") + jsonTypeName(*kind));
    } else {
      const std::string& k = kind->get_ref<const std::string&>();
      if (k == "simulator") {
        source.kind = SourceKind::kSimulator;
      } else if (k == "recording") {
        source.kind = SourceKind::kRecording;
      } else if (k == "live") {
        source.kind = SourceKind::kLive;
      } else {
        r.fail("/source/kind", "unknown source kind " + inQuotes(k) +
                                   " (expected \"simulator\", \"recording\" or \"live\")");
      }
    }
  }
  readSimulator(r, *s, source.kind == SourceKind::kSimulator, source.simulator);
  const bool recording = source.kind == SourceKind::kRecording;
  if (const json* rec = r.object(*s, "/source", "recording", recording)) {
    r.text(*rec, "/source/recording", "path", recording, !recording, source.recordingPath);
  }
  readLive(r, *s, source.live);
}

// A model with its placement: {"path", "units", "up_axis", "position_m", "azimuth_deg",
// "pitch_deg", "roll_deg"}, all but the path optional.
bool readModel(Reader& r, const json& m, const std::string& ptr, ProjectModel& model) {
  const size_t before = r.problems().size();
  r.text(m, ptr, "path", true, false, model.path);
  ModelPlacement& p = model.placement;
  if (const json* v = r.member(m, ptr, "units", false)) {
    std::optional<LengthUnit> unit;
    if (v->is_string()) unit = lengthUnitNamed(v->get<std::string>());
    if (!unit) {
      std::string known;
      for (const std::string& n : lengthUnitNames())
        known += (known.empty() ? "\"" : ", \"") + n + "\"";
      r.fail(ptr + "/units", "expected one of " + known + ", got " +
                                 (v->is_string() ? inQuotes(v->get<std::string>())
                                                 : std::string(jsonTypeName(*v))));
    } else {
      p.units = *unit;
    }
  }
  if (const json* v = r.member(m, ptr, "up_axis", false)) {
    std::optional<UpAxis> up;
    if (v->is_string()) up = upAxisNamed(v->get<std::string>());
    if (!up)
      r.fail(ptr + "/up_axis",
             "expected \"y\" or \"z\", got " + (v->is_string() ? inQuotes(v->get<std::string>())
                                                               : std::string(jsonTypeName(*v))));
    else
      p.up = *up;
  }
  if (const json* v = r.member(m, ptr, "position_m", false)) {
    if (!v->is_array() || v->size() != 3) {
      r.fail(ptr + "/position_m", "expected [x, y, z] in metres");
    } else {
      for (size_t k = 0; k < 3; ++k) {
        const json& c = (*v)[k];
        if (!c.is_number() || !std::isfinite(c.get<double>()))
          r.fail(ptr + "/position_m/" + std::to_string(k), "expected a finite number");
        else
          p.positionM[static_cast<Eigen::Index>(k)] = c.get<double>();
      }
    }
  }
  r.number(m, ptr, "azimuth_deg", false, p.azimuthDeg);
  r.number(m, ptr, "pitch_deg", false, p.pitchDeg);
  r.number(m, ptr, "roll_deg", false, p.rollDeg);
  return r.problems().size() == before;
}

Project readDocument(Reader& r, const json& doc) {
  Project project;
  if (!doc.is_object()) {
    r.fail("", std::string("expected an object, got ") + jsonTypeName(doc));
    return project;
  }
  const json* format = r.member(doc, "", "format", true);
  if (!format) return project;
  if (!format->is_string() || format->get<std::string>() != kProjectFormatName) {
    r.fail("/format", std::string("expected \"") + kProjectFormatName + "\", got " +
                          (format->is_string() ? inQuotes(format->get<std::string>())
                                               : std::string(jsonTypeName(*format))) +
                          ": not a Vantage project file");
    return project;
  }
  const json* version = r.member(doc, "", "version", true);
  if (!version) return project;
  const auto v = r.integer(*version, "/version", 1, std::numeric_limits<int64_t>::max());
  if (!v) return project;
  if (*v > kProjectFormatVersion) {
    r.fail("/version", "the file is version " + std::to_string(*v) +
                           ", newer than this reader, which reads version " +
                           std::to_string(kProjectFormatVersion) + ": a newer Vantage is needed");
    return project;
  }

  r.text(doc, "", "name", true, true, project.name);
  r.text(doc, "", "site", true, false, project.sitePath);
  if (const json* models = r.member(doc, "", "models", false)) {
    if (!models->is_array()) {
      r.fail("/models", std::string("expected an array, got ") + jsonTypeName(*models));
    } else {
      for (size_t i = 0; i < models->size(); ++i) {
        const json& m = (*models)[i];
        const std::string ptr = "/models/" + std::to_string(i);
        if (m.is_string()) {
          if (m.get_ref<const std::string&>().empty())
            r.fail(ptr, "expected a path, got an empty string");
          else
            project.models.push_back({m.get<std::string>(), {}});
        } else if (m.is_object()) {
          ProjectModel model;
          if (readModel(r, m, ptr, model)) project.models.push_back(model);
        } else {
          r.fail(ptr, std::string("expected a path string or an object, got ") + jsonTypeName(m));
        }
      }
    }
  }
  readSource(r, doc, project.source);
  return project;
}

std::string joinLines(const std::string& file, const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) {
    if (!out.empty()) out += '\n';
    if (!file.empty()) out += file + ": ";
    out += line;
  }
  return out;
}

std::string readFileText(const std::string& path) {
  try {
    return readFileBounded(path, kMaxProjectBytes);
  } catch (const FileReadError& e) {
    throw ProjectFileError(e.what());
  }
}

}  // namespace

Project parseProject(const std::string& jsonText, const std::string& file) {
  if (jsonText.size() > kMaxProjectBytes) {
    throw ProjectFileError(joinLines(
        file, {"more than " + std::to_string(kMaxProjectBytes) + " bytes: not a project file"}));
  }
  JsonLimits limits;
  limits.maxBytes = kMaxProjectBytes;
  JsonProblem problem;
  const std::optional<json> parsed = parseJsonBounded(jsonText, limits, &problem);
  if (!parsed) {
    std::string message = problem.message;
    if (!problem.duplicateKey.empty()) {
      message = "duplicate key " + inQuotes(problem.duplicateKey) +
                " (each key may appear once per object)";
    } else if (!problem.pointer.empty()) {
      message += " (at " + problem.pointer + ")";
    }
    throw ProjectFileError(joinLines(file, {message}));
  }
  const json& doc = *parsed;
  Reader reader;
  Project project = readDocument(reader, doc);
  if (!reader.ok()) throw ProjectFileError(joinLines(file, reader.problems()));
  return project;
}

std::string serializeProject(const Project& project) {
  const SimulatorSettings& sim = project.source.simulator;
  const LiveSourceOptions& live = project.source.live;
  ojson doc = ojson::object();
  doc["format"] = kProjectFormatName;
  doc["version"] = kProjectFormatVersion;
  doc["name"] = project.name;
  doc["site"] = project.sitePath;
  ojson models = ojson::array();
  for (const ProjectModel& m : project.models) {
    // A model as it is in its file stays a plain path (as older projects wrote it).
    if (m.placement.isIdentity()) {
      models.push_back(m.path);
      continue;
    }
    const ModelPlacement& p = m.placement;
    ojson o = ojson::object();
    o["path"] = m.path;
    o["units"] = lengthUnitName(p.units);
    o["up_axis"] = upAxisName(p.up);
    o["position_m"] = ojson::array({p.positionM.x(), p.positionM.y(), p.positionM.z()});
    o["azimuth_deg"] = p.azimuthDeg;
    o["pitch_deg"] = p.pitchDeg;
    o["roll_deg"] = p.rollDeg;
    models.push_back(o);
  }
  doc["models"] = models;
  ojson source = ojson::object();
  source["kind"] = kindName(project.source.kind);
  // Every kind's settings are kept, so switching kinds in the tool loses nothing.
  ojson s = ojson::object();
  s["panorama"] = sim.panorama;
  s["sensor_profile"] = sim.sensorProfile;
  s["seed"] = sim.seed;
  s["duration_s"] = sim.durationSec;
  s["fps"] = sim.fps;
  s["initial_azimuth_deg"] = sim.initialAzimuthDeg;
  s["hold_s"] = sim.holdSec;
  if (sim.tiltErrorDeg >= 0) s["tilt_error_deg"] = sim.tiltErrorDeg;
  s["manual_head"] = sim.manualHead;
  source["simulator"] = s;
  source["recording"] = ojson{{"path", project.source.recordingPath}};
  ojson l = ojson::object();
  l["camera"] = live.camera;
  l["udp_port"] = live.udpPort;
  l["bind_address"] = live.bindAddress;
  source["live"] = l;
  doc["source"] = source;

  std::string text;
  try {
    text = doc.dump(2, ' ', false, ojson::error_handler_t::strict);
  } catch (const ojson::type_error&) {
    throw ProjectFileError("a name or path of the project is not valid UTF-8");
  }
  text += '\n';
  parseProject(text);  // non-finite numbers are written as null and refused here
  return text;
}

Project loadProject(const std::string& path) { return parseProject(readFileText(path), path); }

void saveProject(const Project& project, const std::string& path) {
  std::string text;
  try {
    text = serializeProject(project);
  } catch (const ProjectFileError& e) {
    throw ProjectFileError(path + ": " + e.what());
  }
  writeFileAtomic(path, text);
}

std::string resolveProjectPath(const std::string& projectPath, const std::string& relative) {
  const fs::path rel(relative);
  if (rel.is_absolute()) return rel.lexically_normal().string();
  const fs::path folder = fs::absolute(fs::path(projectPath)).parent_path();
  return (folder / rel).lexically_normal().string();
}

std::string pathForProject(const std::string& path, const std::string& projectPath) {
  std::error_code ec;
  const fs::path a = fs::absolute(fs::path(path), ec).lexically_normal();
  const fs::path folder = fs::absolute(fs::path(projectPath), ec).parent_path().lexically_normal();
  const fs::path rel = a.lexically_relative(folder);
  if (rel.empty() || *rel.begin() == "..") return a.string();
  return rel.generic_string();
}

bool sameSettings(const SimulatorSettings& a, const SimulatorSettings& b) {
  return a.panorama == b.panorama && a.sensorProfile == b.sensorProfile && a.seed == b.seed &&
         a.durationSec == b.durationSec && a.fps == b.fps &&
         a.initialAzimuthDeg == b.initialAzimuthDeg && a.holdSec == b.holdSec &&
         a.manualHead == b.manualHead && a.tiltErrorDeg == b.tiltErrorDeg;
}

bool sameSettings(const SourceSettings& a, const SourceSettings& b) {
  return a.kind == b.kind && sameSettings(a.simulator, b.simulator) &&
         a.recordingPath == b.recordingPath && a.live.camera == b.live.camera &&
         a.live.udpPort == b.live.udpPort && a.live.bindAddress == b.live.bindAddress;
}

std::string findPanorama(const std::string& name, const std::string& projectPath) {
  if (name.empty()) throw ProjectFileError("no panorama named (an empty file name)");
  std::vector<std::string> looked;
  auto isFile = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
  };
  const std::string direct = fs::path(name).is_absolute() || projectPath.empty()
                                 ? fs::absolute(fs::path(name)).lexically_normal().string()
                                 : resolveProjectPath(projectPath, name);
  if (isFile(direct)) return direct;
  looked.push_back(direct);

  const std::string fileName = fs::path(name).filename().string();
  const char* env = std::getenv("VANTAGE_DATA_DIR");
  if (env && *env) {
    const std::string p = (fs::path(env) / fileName).lexically_normal().string();
    if (isFile(p)) return p;
    looked.push_back(p + " ($VANTAGE_DATA_DIR)");
  } else {
    looked.push_back("$VANTAGE_DATA_DIR (not set)");
  }
  const std::string builtIn = VANTAGE_DEFAULT_DATA_DIR;
  if (!builtIn.empty()) {
    const std::string p = (fs::path(builtIn) / fileName).lexically_normal().string();
    if (isFile(p)) return p;
    looked.push_back(p + " (the data folder of the build)");
  }
  std::string message = "panorama " + inQuotes(name) + " not found; looked in:";
  for (const std::string& l : looked) message += " " + l + ";";
  message.pop_back();
  throw ProjectFileError(message);
}

}  // namespace vantage
