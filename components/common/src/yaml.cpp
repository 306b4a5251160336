#include "sa/common/yaml.hpp"

#include <sstream>
#include <vector>

#include <yaml-cpp/anchor.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "sa/common/error.hpp"

namespace sa {

std::string yaml_position(const YAML::Node& node, const std::string& file) {
  const YAML::Mark m = node.Mark();
  if (m.is_null() || m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string yaml_error(const YAML::Exception& e, const std::string& file) {
  if (e.mark.is_null() || e.mark.line < 0) return file + ": " + e.msg;
  return file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + e.msg;
}

namespace {

// Counts the nodes of the document as if every alias were expanded, from the parser's
// events: an anchored node's expanded size is the count between its start and its end;
// an alias adds the size of its anchor.
class ExpansionCounter final : public YAML::EventHandler {
 public:
  explicit ExpansionCounter(std::string file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { leaf(m, a); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a, const std::string&) override { leaf(m, a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override { add(m, a < sizes_.size() ? sizes_[a] : 1); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    open(m, a);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    open(m, a);
  }
  void OnMapEnd() override { close(); }

 private:
  void add(const YAML::Mark& m, uint64_t n) {
    count_ += n;
    if (count_ > kMaxYamlExpandedNodes) {
      throw ConfigError(file_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) +
                        ": YAML aliases expand this document to more than " + std::to_string(kMaxYamlExpandedNodes) +
                        " nodes (nested aliases such as an alias bomb are refused)");
    }
  }
  void record(YAML::anchor_t a, uint64_t size) {
    if (a == YAML::NullAnchor) return;
    if (sizes_.size() <= a) sizes_.resize(a + 1, 1);
    sizes_[a] = size;
  }
  void leaf(const YAML::Mark& m, YAML::anchor_t a) {
    add(m, 1);
    record(a, 1);
  }
  void open(const YAML::Mark& m, YAML::anchor_t a) {
    add(m, 1);
    stack_.push_back({a, count_ - 1});
  }
  void close() {
    record(stack_.back().anchor, count_ - stack_.back().start);
    stack_.pop_back();
  }

  struct Open {
    YAML::anchor_t anchor;
    uint64_t start;
  };
  std::string file_;
  uint64_t count_ = 0;  // <= kMaxYamlExpandedNodes + the largest anchor, so no overflow
  std::vector<uint64_t> sizes_;
  std::vector<Open> stack_;
};

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    ExpansionCounter counter(file);
    while (parser.HandleNextDocument(counter)) {
    }
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null() || e.mark.line < 0) throw ConfigError(file + ": YAML syntax error: " + e.msg);
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  }
}

}  // namespace sa
