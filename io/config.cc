#include "io/config.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/numbers.h"
#include "core/status_macros.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "yaml-cpp/depthguard.h"
#include "yaml-cpp/eventhandler.h"

namespace orpose {
namespace {

// A short description of what a YAML node holds, for "found ..." in messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return absl::StrCat("'", node.Scalar(), "'");
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing";
  }
}

absl::StatusOr<double> ScalarToDouble(const YAML::Node& node) {
  double value = 0.0;
  if (!node.IsScalar() || !absl::SimpleAtod(node.Scalar(), &value) || !std::isfinite(value)) {
    return absl::InvalidArgumentError(absl::StrCat("expected a finite number, found ",
                                                   Describe(node)));
  }
  return value;
}

absl::StatusOr<int> ScalarToInt(const YAML::Node& node) {
  int value = 0;
  if (!node.IsScalar() || !absl::SimpleAtoi(node.Scalar(), &value)) {
    return absl::InvalidArgumentError(absl::StrCat("expected an integer, found ",
                                                   Describe(node)));
  }
  return value;
}

absl::StatusOr<bool> ScalarToBool(const YAML::Node& node) {
  if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
  }
  return absl::InvalidArgumentError(absl::StrCat("expected true or false, found ",
                                                 Describe(node)));
}

absl::StatusOr<std::string> ScalarToString(const YAML::Node& node) {
  if (!node.IsScalar()) {
    return absl::InvalidArgumentError(absl::StrCat("expected a string, found ", Describe(node)));
  }
  return node.Scalar();
}

// A deep copy of `node` made programmatically: it carries no source position.
YAML::Node WithoutMarks(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return YAML::Node(node.Scalar());
    case YAML::NodeType::Sequence: {
      YAML::Node copy(YAML::NodeType::Sequence);
      for (const YAML::Node& element : node) copy.push_back(WithoutMarks(element));
      return copy;
    }
    case YAML::NodeType::Map: {
      YAML::Node copy(YAML::NodeType::Map);
      for (const auto& entry : node) copy[WithoutMarks(entry.first)] = WithoutMarks(entry.second);
      return copy;
    }
    default:
      return YAML::Node(YAML::NodeType::Null);
  }
}

// Levenshtein distance, for "did you mean".
int EditDistance(absl::string_view a, absl::string_view b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// A near miss of `word` among `candidates` (at most 2 edits and fewer than half its letters).
std::string Closest(absl::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_distance = 3;
  for (const std::string& candidate : candidates) {
    const int distance = EditDistance(word, candidate);
    if (distance < best_distance && 2 * distance < static_cast<int>(candidate.size())) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

// Walks the parser's events once, before any node is built, and records the first of: a
// second document, a key repeated in one mapping, an alias (whose expansion is unbounded:
// "alias bombs"), nesting deeper than kMaxYamlDepth. Linear in the text's length.
class StrictYamlChecker : public YAML::EventHandler {
 public:
  const std::string& error() const { return error_; }
  int error_line() const { return error_line_; }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { OnNode(mark, "~", true); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    Fail(mark, "aliases (*name) are not accepted in configs; write the value out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    OnNode(mark, value, true);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    OnNode(mark, "", false);
    Push(mark, false);
  }
  void OnSequenceEnd() override { levels_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    OnNode(mark, "", false);
    Push(mark, true);
  }
  void OnMapEnd() override { levels_.pop_back(); }

 private:
  struct Level {
    bool is_map = false;
    bool next_is_key = true;
    std::map<std::string, int> key_lines;  // 1-based
  };

  void Fail(const YAML::Mark& mark, std::string message) {
    if (!error_.empty()) return;
    error_ = std::move(message);
    error_line_ = mark.line + 1;
  }
  void Push(const YAML::Mark& mark, bool is_map) {
    if (levels_.size() >= static_cast<std::size_t>(kMaxYamlDepth)) {
      Fail(mark, absl::StrCat("nested deeper than ", kMaxYamlDepth, " levels"));
    }
    levels_.push_back(Level{is_map, true, {}});
  }
  // A node at the current level: for a mapping, keys and values alternate.
  void OnNode(const YAML::Mark& mark, const std::string& text, bool scalar) {
    if (levels_.empty() || !levels_.back().is_map) return;
    Level& level = levels_.back();
    const bool is_key = level.next_is_key;
    level.next_is_key = !level.next_is_key;
    if (!is_key || !scalar) return;
    const auto [it, inserted] = level.key_lines.emplace(text, mark.line + 1);
    if (!inserted) {
      Fail(mark, absl::StrCat("duplicate key '", text, "' (first at line ", it->second, ")"));
    }
  }

  std::vector<Level> levels_;
  std::string error_;
  int error_line_ = 0;
};

}  // namespace

absl::StatusOr<std::string> ReadRegularFile(const std::string& path, std::size_t max_bytes,
                                            absl::string_view what) {
  struct stat info {};
  if (path.empty()) return absl::InvalidArgumentError(absl::StrCat("empty ", what, " path"));
  if (::stat(path.c_str(), &info) != 0) {
    const int error = errno;
    const std::string reason = error == ENOENT ? "no such file" : std::strerror(error);
    return error == ENOENT || error == ENOTDIR
               ? absl::NotFoundError(absl::StrCat(path, ": cannot open the ", what, ": ", reason))
               : absl::InvalidArgumentError(
                     absl::StrCat(path, ": cannot open the ", what, ": ", reason));
  }
  if (!S_ISREG(info.st_mode)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the ", what, " is not a regular file",
                     S_ISDIR(info.st_mode) ? " (a directory)" : ""));
  }
  if (static_cast<std::size_t>(info.st_size) > max_bytes) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": the ", what, " has ", info.st_size,
                                                   " bytes; at most ", max_bytes,
                                                   " are accepted"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot open the ", what, ": ", std::strerror(errno)));
  }
  std::string text(65536, '\0');
  std::string result;
  while (in && result.size() <= max_bytes) {
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    result.append(text.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) return absl::DataLossError(absl::StrCat(path, ": read error"));
  if (result.size() > max_bytes) {  // grew while being read
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the ", what, " has more than ", max_bytes, " bytes"));
  }
  return result;
}

absl::StatusOr<YAML::Node> LoadYamlDocument(const std::string& text,
                                            const std::string& source_name) {
  const auto invalid = [&source_name](int line, absl::string_view message) {
    return absl::InvalidArgumentError(
        absl::StrCat(source_name, ":", std::max(line, 1), ": invalid YAML: ", message));
  };
  try {
    std::stringstream stream(text);
    YAML::Parser parser(stream);
    StrictYamlChecker checker;
    int documents = 0;
    while (parser.HandleNextDocument(checker)) {
      if (!checker.error().empty()) return invalid(checker.error_line(), checker.error());
      if (++documents > 1) {
        return absl::InvalidArgumentError(absl::StrCat(
            source_name, ": a second YAML document ('---'); a config is one document"));
      }
    }
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    return invalid(e.mark.line + 1, absl::StrCat("nested deeper than ", kMaxYamlDepth, " levels"));
  } catch (const YAML::Exception& e) {
    return invalid(e.mark.line + 1, e.msg);
  }
}

std::string ConfigDir() {
  if (const char* dir = std::getenv("ORPOSE_CONFIG_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return ORPOSE_CONFIG_DIR;
}

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      keys_read_(std::make_shared<std::set<std::string>>()) {}

absl::StatusOr<ConfigNode> ConfigNode::LoadFile(const std::string& path) {
  ORPOSE_ASSIGN_OR_RETURN(const std::string text,
                          ReadRegularFile(path, kMaxConfigBytes, "config file"));
  return FromString(text, path);
}

absl::StatusOr<ConfigNode> ConfigNode::FromString(const std::string& text,
                                                  const std::string& source_name) {
  ORPOSE_ASSIGN_OR_RETURN(const YAML::Node root, LoadYamlDocument(text, source_name));
  return FromYaml(root, source_name, "");
}

absl::StatusOr<ConfigNode> ConfigNode::FromYaml(YAML::Node node, const std::string& file,
                                                const std::string& path) {
  if (!node.IsMap()) {
    const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
    return absl::InvalidArgumentError(absl::StrCat(file, ":", line, ": ",
                                                   path.empty() ? "(document)" : path,
                                                   ": expected a mapping, found ", Describe(node)));
  }
  return ConfigNode(node, std::make_shared<const std::string>(file), path);
}

int ConfigNode::line() const { return node_.Mark().line >= 0 ? node_.Mark().line + 1 : 1; }

bool ConfigNode::Has(absl::string_view key) const {
  keys_read_->insert(std::string(key));  // a key the reader asks about is a known key
  const YAML::Node child = node_[std::string(key)];
  return child.IsDefined();
}

std::string ConfigNode::KeyPath(absl::string_view key) const {
  if (path_.empty()) return std::string(key);
  if (key.empty()) return path_;
  return absl::StrCat(path_, ".", key);
}

std::string ConfigNode::Where(const YAML::Mark& mark) const {
  if (mark.line >= 0) return absl::StrCat(*file_, ":", mark.line + 1);
  return absl::StrCat(*file_, " (--set)");  // a node made by a command-line override
}

absl::Status ConfigNode::Error(absl::string_view key, absl::string_view message) const {
  YAML::Mark mark = node_.Mark();
  if (!key.empty()) {
    const YAML::Node child = node_[std::string(key)];
    if (child.IsDefined()) mark = child.Mark();
  }
  const std::string where = KeyPath(key);
  return absl::InvalidArgumentError(absl::StrCat(
      Where(mark), ": ", where.empty() ? "(document)" : where, ": ", message));
}

absl::Status ConfigNode::MissingKey(absl::string_view key) const {
  // A misspelt key is the likelier mistake: name it first.
  std::vector<std::string> unread;
  for (const auto& entry : node_) {
    const std::string present = entry.first.as<std::string>("");
    if (keys_read_->count(present) == 0) unread.push_back(present);
  }
  const std::string near_miss = Closest(key, unread);
  if (!near_miss.empty()) {
    return Error(near_miss, absl::StrCat("unknown key '", near_miss, "' — did you mean '", key,
                                         "'? (the required key '", KeyPath(key),
                                         "' is missing)"));
  }
  return Error("", absl::StrCat("missing required key '", KeyPath(key), "'"));
}

absl::StatusOr<YAML::Node> ConfigNode::Lookup(absl::string_view key) const {
  keys_read_->insert(std::string(key));
  YAML::Node child = node_[std::string(key)];
  if (!child.IsDefined()) return MissingKey(key);
  return child;
}

// Reads one scalar with `convert`, turning its message into "<file>:<line>: <key>: ...".
#define ORPOSE_CONFIG_GET_SCALAR(convert)                                    \
  if (!Has(key)) {                                                           \
    keys_read_->insert(std::string(key));                                    \
    return absl::OkStatus();                                                 \
  }                                                                          \
  absl::StatusOr<YAML::Node> node = Lookup(key);                             \
  if (!node.ok()) return node.status();                                      \
  auto converted = convert(*node);                                           \
  if (!converted.ok()) return Error(key, converted.status().message());      \
  *value = *converted;                                                       \
  return absl::OkStatus();

absl::Status ConfigNode::Get(absl::string_view key, bool* value) const {
  ORPOSE_CONFIG_GET_SCALAR(ScalarToBool)
}
absl::Status ConfigNode::Get(absl::string_view key, int* value) const {
  ORPOSE_CONFIG_GET_SCALAR(ScalarToInt)
}
absl::Status ConfigNode::Get(absl::string_view key, double* value) const {
  ORPOSE_CONFIG_GET_SCALAR(ScalarToDouble)
}
absl::Status ConfigNode::Get(absl::string_view key, std::string* value) const {
  ORPOSE_CONFIG_GET_SCALAR(ScalarToString)
}

#undef ORPOSE_CONFIG_GET_SCALAR

namespace {

template <typename T, typename Convert>
absl::Status ReadSequence(const YAML::Node& node, Convert convert, std::vector<T>* values,
                          std::string* error) {
  if (!node.IsSequence()) {
    *error = absl::StrCat("expected a sequence, found ", Describe(node));
    return absl::InvalidArgumentError(*error);
  }
  std::vector<T> result;
  for (std::size_t i = 0; i < node.size(); ++i) {
    auto converted = convert(node[i]);
    if (!converted.ok()) {
      *error = absl::StrCat("element ", i, ": ", converted.status().message());
      return absl::InvalidArgumentError(*error);
    }
    result.push_back(*converted);
  }
  *values = std::move(result);
  return absl::OkStatus();
}

}  // namespace

#define ORPOSE_CONFIG_GET_SEQUENCE(T, convert)                                   \
  keys_read_->insert(std::string(key));                                          \
  if (!Has(key)) return absl::OkStatus();                                        \
  std::string error;                                                             \
  if (!ReadSequence<T>(node_[std::string(key)], convert, value, &error).ok()) {  \
    return Error(key, error);                                                    \
  }                                                                              \
  return absl::OkStatus();

absl::Status ConfigNode::Get(absl::string_view key, std::vector<double>* value) const {
  ORPOSE_CONFIG_GET_SEQUENCE(double, ScalarToDouble)
}
absl::Status ConfigNode::Get(absl::string_view key, std::vector<int>* value) const {
  ORPOSE_CONFIG_GET_SEQUENCE(int, ScalarToInt)
}
absl::Status ConfigNode::Get(absl::string_view key, std::vector<std::string>* value) const {
  ORPOSE_CONFIG_GET_SEQUENCE(std::string, ScalarToString)
}

#undef ORPOSE_CONFIG_GET_SEQUENCE

absl::Status ConfigNode::GetEnum(absl::string_view key, const std::vector<std::string>& allowed,
                                 std::string* value) const {
  std::string read = *value;
  if (absl::Status status = Get(key, &read); !status.ok()) return status;
  for (const std::string& name : allowed) {
    if (name == read) {
      *value = read;
      return absl::OkStatus();
    }
  }
  return Error(key, absl::StrCat("unknown value '", read, "'; known: ",
                                 absl::StrJoin(allowed, ", ")));
}

absl::Status ConfigNode::GetInRange(absl::string_view key, double lo, double hi,
                                    double* value) const {
  double read = *value;
  if (absl::Status status = Get(key, &read); !status.ok()) return status;
  if (!(read >= lo && read <= hi)) {
    return Error(key, absl::StrCat("expected a value in [", lo, ", ", hi, "], found ", read));
  }
  *value = read;
  return absl::OkStatus();
}

absl::Status ConfigNode::GetInRange(absl::string_view key, int lo, int hi, int* value) const {
  int read = *value;
  if (absl::Status status = Get(key, &read); !status.ok()) return status;
  if (read < lo || read > hi) {
    return Error(key, absl::StrCat("expected an integer in [", lo, ", ", hi, "], found ", read));
  }
  *value = read;
  return absl::OkStatus();
}

absl::StatusOr<ConfigNode> ConfigNode::Child(absl::string_view key) const {
  absl::StatusOr<YAML::Node> node = Lookup(key);
  if (!node.ok()) return node.status();
  if (!node->IsMap()) return Error(key, absl::StrCat("expected a mapping, found ", Describe(*node)));
  return ConfigNode(*node, file_, KeyPath(key));
}

absl::StatusOr<std::vector<ConfigNode>> ConfigNode::ChildList(absl::string_view key) const {
  absl::StatusOr<YAML::Node> node = Lookup(key);
  if (!node.ok()) return node.status();
  if (!node->IsSequence()) {
    return Error(key, absl::StrCat("expected a sequence of mappings, found ", Describe(*node)));
  }
  std::vector<ConfigNode> children;
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node element = (*node)[i];
    const std::string element_path = absl::StrCat(KeyPath(key), "[", i, "]");
    if (!element.IsMap()) {
      return absl::InvalidArgumentError(absl::StrCat(Where(element.Mark()), ": ", element_path,
                                                     ": expected a mapping, found ",
                                                     Describe(element)));
    }
    children.push_back(ConfigNode(element, file_, element_path));
  }
  return children;
}

absl::Status ConfigNode::CheckNoUnknownKeys() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>("");
    if (keys_read_->count(key) == 0) {
      const std::string near_miss = Closest(key, KnownKeys());
      return absl::InvalidArgumentError(absl::StrCat(
          Where(entry.first.Mark()), ": ", KeyPath(key), ": unknown key '", key, "'",
          near_miss.empty() ? std::string() : absl::StrCat(" — did you mean '", near_miss, "'?"),
          keys_read_->empty() ? std::string()
                              : absl::StrCat("; known keys: ", absl::StrJoin(*keys_read_, ", "))));
    }
  }
  return absl::OkStatus();
}

std::vector<std::string> ConfigNode::KnownKeys() const {
  return std::vector<std::string>(keys_read_->begin(), keys_read_->end());
}

absl::Status ApplyOverride(absl::string_view assignment, YAML::Node* root) {
  const std::size_t equals = assignment.find('=');
  if (equals == absl::string_view::npos || equals == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--set ", assignment, ": expected key.path=value"));
  }
  const std::string path(assignment.substr(0, equals));
  const std::string text(assignment.substr(equals + 1));
  absl::StatusOr<YAML::Node> parsed = LoadYamlDocument(text, absl::StrCat("--set ", path));
  if (!parsed.ok()) return parsed.status();
  YAML::Node value = *parsed;
  value = (!value.IsDefined() || value.IsNull()) ? YAML::Node(text) : WithoutMarks(value);

  // Split "a.b[2].c" into steps: a mapping key or a sequence index.
  struct Step {
    std::string key;
    int index = -1;
  };
  std::vector<Step> steps;
  for (absl::string_view part : absl::StrSplit(path, '.')) {
    absl::string_view rest = part;
    const std::size_t bracket = rest.find('[');
    const std::string key(rest.substr(0, bracket));
    if (key.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("--set ", path, ": empty key in the path"));
    }
    steps.push_back({key, -1});
    rest = bracket == absl::string_view::npos ? absl::string_view() : rest.substr(bracket);
    while (!rest.empty()) {
      const std::size_t close = rest.find(']');
      int index = 0;
      if (rest[0] != '[' || close == absl::string_view::npos ||
          !absl::SimpleAtoi(rest.substr(1, close - 1), &index) || index < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("--set ", path, ": malformed index in '", part, "'"));
      }
      steps.push_back({"", index});
      rest = rest.substr(close + 1);
    }
  }

  // yaml-cpp nodes are handles: walking with operator[] and reassigning a handle would
  // rebind it, so we keep a chain of handles and assign through the last one. A missing
  // mapping on the way is created and an index one past a sequence's end appends an element:
  // the config reader, strict about unknown keys, then catches a misspelt path.
  YAML::Node current = *root;
  std::string walked;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& step = steps[i];
    const bool last = i + 1 == steps.size();
    if (step.index >= 0) {
      const int size = current.IsSequence() ? static_cast<int>(current.size()) : -1;
      if (size < 0 || step.index > size) {
        return absl::InvalidArgumentError(absl::StrCat(
            "--set ", path, ": ", walked,
            size < 0 ? " is not a sequence"
                     : absl::StrCat(" has ", size, " element(s); [", step.index,
                                    "] is neither one of them nor the next (append) one")));
      }
      walked = absl::StrCat(walked, "[", step.index, "]");
      if (last) {
        if (step.index == size) {
          current.push_back(value);
        } else {
          current[step.index] = value;
        }
        return absl::OkStatus();
      }
      if (step.index == size) current.push_back(YAML::Node(YAML::NodeType::Map));
      current.reset(current[step.index]);
    } else {
      if (!current.IsMap()) {
        return absl::InvalidArgumentError(absl::StrCat(
            "--set ", path, ": ", walked.empty() ? "the document" : walked, " is not a mapping"));
      }
      walked = walked.empty() ? step.key : absl::StrCat(walked, ".", step.key);
      if (last) {
        current[step.key] = value;
        return absl::OkStatus();
      }
      if (!current[step.key].IsDefined()) {
        current[step.key] = YAML::Node(steps[i + 1].index >= 0 ? YAML::NodeType::Sequence
                                                               : YAML::NodeType::Map);
      }
      current.reset(current[step.key]);
    }
  }
  return absl::OkStatus();
}

absl::Status WriteTextFileAtomically(const std::string& path, const std::string& text) {
  const std::string temporary = absl::StrCat(path, ".tmp-", ::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      return absl::PermissionDeniedError(
          absl::StrCat(path, ": cannot write ", temporary, ": ", std::strerror(errno)));
    }
    out << text;
    out.flush();
    if (!out) {
      const std::string reason = std::strerror(errno);
      out.close();
      std::remove(temporary.c_str());
      return absl::DataLossError(absl::StrCat(path, ": write failed: ", reason));
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    return absl::PermissionDeniedError(absl::StrCat(path, ": cannot rename the temporary file"));
  }
  return absl::OkStatus();
}

namespace {

constexpr int kTemporarySlots = 64;
std::atomic<const char*> temporary_paths[kTemporarySlots];

void RemoveTemporariesAndExit(int signal) {
  // Only async-signal-safe calls here.
  for (std::atomic<const char*>& slot : temporary_paths) {
    const char* path = slot.load();
    if (path == nullptr) continue;
    if (::unlink(path) != 0) ::rmdir(path);
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

}  // namespace

ScopedTemporaryPaths::ScopedTemporaryPaths(std::vector<std::string> paths)
    : paths_(std::move(paths)) {
  int next = 0;
  for (const std::string& path : paths_) {
    for (; next < kTemporarySlots; ++next) {
      const char* expected = nullptr;
      if (temporary_paths[next].compare_exchange_strong(expected, path.c_str())) {
        slots_.push_back(next++);
        break;
      }
    }
  }
}

ScopedTemporaryPaths::~ScopedTemporaryPaths() {
  for (int slot : slots_) temporary_paths[slot].store(nullptr);
}

void InstallTemporaryCleanup() {
  for (int signal : {SIGTERM, SIGHUP, SIGINT}) std::signal(signal, RemoveTemporariesAndExit);
}

}  // namespace orpose
