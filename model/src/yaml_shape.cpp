#include "yaml_shape.hpp"

#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/parser.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"

namespace ferro {
namespace {

class ShapeCheck final : public YAML::EventHandler {
 public:
  explicit ShapeCheck(std::string label) : label_(std::move(label)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { node(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    fail(mark, "anchors and aliases (*name) are not accepted; write the value out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    node(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { --depth_; }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { --depth_; }

 private:
  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& problem) const {
    throw ConfigError(label_, "", fmt::format("line {}: {}", mark.line + 1, problem));
  }
  void node(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) fail(mark, "anchors (&name) are not accepted; write the value out");
    if (++nodes_ > bounds::kMaxYamlNodes) {
      fail(mark, fmt::format("more than {} values; no Ferro file needs that many", bounds::kMaxYamlNodes));
    }
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    node(mark, anchor);
    if (++depth_ > bounds::kMaxYamlDepth) {
      fail(mark, fmt::format("nested more than {} lists or mappings deep", bounds::kMaxYamlDepth));
    }
  }

  std::string label_;
  std::size_t nodes_ = 0;
  int depth_ = 0;
};

}  // namespace

void checkYamlShape(const std::string& text, const std::string& label) {
  std::istringstream stream(text);
  ShapeCheck check(label);
  try {
    YAML::Parser parser(stream);
    parser.HandleNextDocument(check);
  } catch (const YAML::Exception& e) {
    throw ConfigError(label, "", std::string("not valid YAML: ") + e.what());
  }
}

}  // namespace ferro
