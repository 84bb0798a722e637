#include "core/authoring/project_commands.h"

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <utility>

namespace vantage::project_commands {

namespace {

// Swaps one part of the project between two values. Commands with the same non-empty
// mergeKey executed one after the other are one step.
template <typename T>
class ProjectChange : public SiteCommand {
 public:
  using Access = std::function<T&(Project&)>;
  ProjectChange(Project& project, std::string description, Access access, T value,
                std::string mergeKey = "")
      : project_(project),
        description_(std::move(description)),
        access_(std::move(access)),
        value_(std::move(value)),
        mergeKey_(std::move(mergeKey)) {}
  std::string describe() const override { return description_; }
  void redo(Site& /*site*/) override {
    T& slot = access_(project_);
    old_ = slot;
    slot = value_;
  }
  void undo(Site& /*site*/) override { access_(project_) = old_; }
  bool absorb(const SiteCommand& next) override {
    const auto* n = dynamic_cast<const ProjectChange<T>*>(&next);
    if (mergeKey_.empty() || !n || n->mergeKey_ != mergeKey_ || &n->project_ != &project_)
      return false;
    value_ = n->value_;  // keep old_: undo returns to before the whole run
    description_ = n->description_;
    return true;
  }

 private:
  Project& project_;
  std::string description_;
  Access access_;
  T value_;
  T old_{};
  std::string mergeKey_;
};

std::string fileName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

}  // namespace

std::unique_ptr<SiteCommand> setSource(Project& project, SourceSettings source,
                                       std::string description) {
  return std::make_unique<ProjectChange<SourceSettings>>(
      project, std::move(description), [](Project& p) -> SourceSettings& { return p.source; },
      std::move(source));
}

std::unique_ptr<SiteCommand> setPanorama(Project& project, std::string panorama) {
  const std::string what = "Simulate the panorama " + fileName(panorama);
  return std::make_unique<ProjectChange<std::string>>(
      project, what, [](Project& p) -> std::string& { return p.source.simulator.panorama; },
      std::move(panorama));
}

std::unique_ptr<SiteCommand> setSensorProfile(Project& project, std::string profile) {
  const std::string what = "Simulate the " + profile + " sensor";
  return std::make_unique<ProjectChange<std::string>>(
      project, what, [](Project& p) -> std::string& { return p.source.simulator.sensorProfile; },
      std::move(profile));
}

std::unique_ptr<SiteCommand> setSeed(Project& project, uint64_t seed) {
  return std::make_unique<ProjectChange<uint64_t>>(
      project, "Set the simulator's seed to " + std::to_string(seed),
      [](Project& p) -> uint64_t& { return p.source.simulator.seed; }, seed, "seed");
}

std::unique_ptr<SiteCommand> setModels(Project& project, std::vector<ProjectModel> models,
                                       std::string description) {
  return std::make_unique<ProjectChange<std::vector<ProjectModel>>>(
      project, std::move(description),
      [](Project& p) -> std::vector<ProjectModel>& { return p.models; }, std::move(models));
}

std::unique_ptr<SiteCommand> setModelPlacement(Project& project, size_t index,
                                               const ModelPlacement& placement) {
  if (index >= project.models.size())
    throw std::out_of_range("no model " + std::to_string(index + 1) + " in the project");
  const std::string what = "Place model " + fileName(project.models[index].path);
  return std::make_unique<ProjectChange<ModelPlacement>>(
      project, what,
      [index](Project& p) -> ModelPlacement& { return p.models.at(index).placement; }, placement,
      "placement " + std::to_string(index));
}

}  // namespace vantage::project_commands
