#include "core/site/site_document.h"

#include <algorithm>
#include <cassert>
#include <cstdio>
#include <stdexcept>

namespace vantage {

// Several commands as one undo step: redone in order, undone in reverse.
class SiteDocument::GroupCommand : public SiteCommand {
 public:
  explicit GroupCommand(std::string description) : description_(std::move(description)) {}
  std::string describe() const override { return description_; }
  void redo(Site& site) override {
    for (auto& c : commands_) c->redo(site);
  }
  void undo(Site& site) override {
    for (auto it = commands_.rbegin(); it != commands_.rend(); ++it) (*it)->undo(site);
  }
  // Within the group a run of nudges still merges into one command.
  void add(std::unique_ptr<SiteCommand> command) {
    if (!commands_.empty() && commands_.back()->absorb(*command)) return;
    commands_.push_back(std::move(command));
  }
  bool empty() const { return commands_.empty(); }
  std::unique_ptr<SiteCommand> takeSingle() {
    assert(commands_.size() == 1);
    return std::move(commands_.front());
  }
  size_t size() const { return commands_.size(); }

 private:
  std::string description_;
  std::vector<std::unique_ptr<SiteCommand>> commands_;
};

SiteDocument::SiteDocument(Site site) : site_(std::move(site)) {}

SiteDocument::~SiteDocument() = default;
SiteDocument::SiteDocument(SiteDocument&&) noexcept = default;
SiteDocument& SiteDocument::operator=(SiteDocument&&) noexcept = default;

bool SiteDocument::dirty() const {
  return position_ != savedPosition_ || savedLost_ || (group_ && !group_->empty());
}

void SiteDocument::execute(std::unique_ptr<SiteCommand> command) {
  assert(command);
  command->redo(site_);
  ++revision_;
  if (position_ < stack_.size()) {
    if (savedPosition_ > position_) savedLost_ = true;
    stack_.resize(position_);
  }
  if (group_) {
    group_->add(std::move(command));
    return;
  }
  // Merge into the previous command only when that does not rewrite the saved state.
  if (position_ > 0 && position_ != savedPosition_ && stack_[position_ - 1]->absorb(*command))
    return;
  stack_.push_back(std::move(command));
  ++position_;
}

void SiteDocument::beginGroup(std::string description) {
  if (groupDepth_++ == 0) group_ = std::make_unique<GroupCommand>(std::move(description));
}

void SiteDocument::endGroup() {
  assert(groupDepth_ > 0);
  if (--groupDepth_ > 0) return;
  std::unique_ptr<GroupCommand> group = std::move(group_);
  if (group->empty()) return;
  // A group is never merged into the step before it: it is the one step of its action.
  if (group->size() == 1)
    stack_.push_back(group->takeSingle());
  else
    stack_.push_back(std::move(group));
  ++position_;
}

void SiteDocument::undo() {
  assert(!inGroup());
  if (!canUndo()) return;
  stack_[--position_]->undo(site_);
  ++revision_;
}

void SiteDocument::redo() {
  assert(!inGroup());
  if (!canRedo()) return;
  stack_[position_++]->redo(site_);
  ++revision_;
}

std::string SiteDocument::undoDescription() const {
  return canUndo() ? stack_[position_ - 1]->describe() : std::string();
}

std::string SiteDocument::redoDescription() const {
  return canRedo() ? stack_[position_]->describe() : std::string();
}

void SiteDocument::markSaved() {
  savedPosition_ = position_;
  savedLost_ = false;
}

namespace commands {

namespace {

// A command that swaps one part of the site between two values.
template <typename T>
class ChangeCommand : public SiteCommand {
 public:
  using Access = std::function<T&(Site&)>;
  ChangeCommand(std::string description, Access access, T value)
      : description_(std::move(description)),
        access_(std::move(access)),
        value_(std::move(value)) {}
  std::string describe() const override { return description_; }
  void redo(Site& site) override {
    T& slot = access_(site);
    old_ = slot;
    slot = value_;
  }
  void undo(Site& site) override { access_(site) = old_; }

 protected:
  std::string description_;
  Access access_;
  T value_;
  T old_{};
};

Landmark& landmarkById(Site& site, int id) {
  for (Landmark& lm : site.landmarks)
    if (lm.id == id) return lm;
  throw std::invalid_argument("no landmark with id " + std::to_string(id));
}

std::string format(const char* fmt, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

class SetThetaSV : public SiteCommand {
 public:
  explicit SetThetaSV(double thetaSVDeg) : value_(thetaSVDeg) {}
  std::string describe() const override { return format("Set theta_SV to %.2f deg", value_); }
  void redo(Site& site) override {
    old_ = site.calibration;
    site.calibration.setThetaSV(value_);
  }
  void undo(Site& site) override { site.calibration = old_; }
  bool absorb(const SiteCommand& next) override {
    const auto* n = dynamic_cast<const SetThetaSV*>(&next);
    if (!n) return false;
    value_ = n->value_;  // keep our old_: undo returns to before the whole run
    return true;
  }

 private:
  double value_;
  SensorCalibration old_;
};

class AddLandmark : public SiteCommand {
 public:
  explicit AddLandmark(Landmark lm) : lm_(std::move(lm)) {}
  std::string describe() const override {
    return "Add landmark " + std::to_string(lm_.id) +
           (lm_.label.empty() ? "" : " '" + lm_.label + "'");
  }
  void redo(Site& site) override {
    for (const Landmark& other : site.landmarks)
      if (other.id == lm_.id)
        throw std::invalid_argument("landmark id " + std::to_string(lm_.id) + " exists");
    site.landmarks.push_back(lm_);
  }
  void undo(Site& site) override {
    auto& v = site.landmarks;
    v.erase(std::remove_if(v.begin(), v.end(), [&](const Landmark& l) { return l.id == lm_.id; }),
            v.end());
  }

 private:
  Landmark lm_;
};

class RemoveLandmark : public SiteCommand {
 public:
  explicit RemoveLandmark(int id) : id_(id) {}
  std::string describe() const override { return "Delete landmark " + std::to_string(id_); }
  void redo(Site& site) override {
    auto& v = site.landmarks;
    const auto it =
        std::find_if(v.begin(), v.end(), [&](const Landmark& l) { return l.id == id_; });
    if (it == v.end()) throw std::invalid_argument("no landmark with id " + std::to_string(id_));
    index_ = static_cast<size_t>(it - v.begin());
    removed_ = *it;
    v.erase(it);
  }
  void undo(Site& site) override {
    site.landmarks.insert(site.landmarks.begin() + static_cast<long>(index_), removed_);
  }

 private:
  int id_;
  size_t index_ = 0;
  Landmark removed_;
};

}  // namespace

std::unique_ptr<SiteCommand> setCalibration(const SensorCalibration& calibration,
                                            const CalibrationInfo& info, std::string description) {
  struct Both {
    SensorCalibration c;
    CalibrationInfo i;
  };
  class SetCalibration : public SiteCommand {
   public:
    SetCalibration(Both v, std::string description)
        : value_(std::move(v)), description_(std::move(description)) {}
    std::string describe() const override { return description_; }
    void redo(Site& s) override {
      old_ = {s.calibration, s.calibrationInfo};
      s.calibration = value_.c;
      s.calibrationInfo = value_.i;
    }
    void undo(Site& s) override {
      s.calibration = old_.c;
      s.calibrationInfo = old_.i;
    }

   private:
    Both value_, old_;
    std::string description_;
  };
  return std::make_unique<SetCalibration>(Both{calibration, info}, std::move(description));
}

std::unique_ptr<SiteCommand> setThetaSV(double thetaSVDeg) {
  return std::make_unique<SetThetaSV>(thetaSVDeg);
}

std::unique_ptr<SiteCommand> addLandmark(Landmark landmark) {
  return std::make_unique<AddLandmark>(std::move(landmark));
}

std::unique_ptr<SiteCommand> removeLandmark(int id) { return std::make_unique<RemoveLandmark>(id); }

std::unique_ptr<SiteCommand> replaceLandmark(Landmark landmark) {
  const int id = landmark.id;
  return std::make_unique<ChangeCommand<Landmark>>(
      "Recapture landmark " + std::to_string(id),
      [id](Site& s) -> Landmark& { return landmarkById(s, id); }, std::move(landmark));
}

std::unique_ptr<SiteCommand> nudgeLandmark(Landmark landmark) {
  class NudgeLandmark : public ChangeCommand<Landmark> {
   public:
    using ChangeCommand<Landmark>::ChangeCommand;
    bool absorb(const SiteCommand& next) override {
      const auto* n = dynamic_cast<const NudgeLandmark*>(&next);
      if (!n || n->value_.id != value_.id) return false;
      value_ = n->value_;  // keep old_: undo returns to before the whole run
      return true;
    }
  };
  const int id = landmark.id;
  return std::make_unique<NudgeLandmark>(
      "Nudge landmark " + std::to_string(id),
      [id](Site& s) -> Landmark& { return landmarkById(s, id); }, std::move(landmark));
}

std::unique_ptr<SiteCommand> renameLandmark(int id, std::string label) {
  return std::make_unique<ChangeCommand<std::string>>(
      "Rename landmark " + std::to_string(id) + " to '" + label + "'",
      [id](Site& s) -> std::string& { return landmarkById(s, id).label; }, std::move(label));
}

std::unique_ptr<SiteCommand> setLandmarkEnabled(int id, bool enabled) {
  return std::make_unique<ChangeCommand<bool>>(
      (enabled ? "Enable landmark " : "Disable landmark ") + std::to_string(id),
      [id](Site& s) -> bool& { return landmarkById(s, id).enabled; }, enabled);
}

std::unique_ptr<SiteCommand> setMatcher(const SiteMatcher& matcher) {
  return std::make_unique<ChangeCommand<SiteMatcher>>(
      "Change matcher settings", [](Site& s) -> SiteMatcher& { return s.matcher; }, matcher);
}

std::unique_ptr<SiteCommand> setSiteInfo(std::string name, std::string notes) {
  struct Info {
    std::string name, notes;
  };
  class SetInfo : public SiteCommand {
   public:
    explicit SetInfo(Info v) : value_(std::move(v)) {}
    std::string describe() const override { return "Edit site name and notes"; }
    void redo(Site& s) override {
      old_ = {s.name, s.notes};
      s.name = value_.name;
      s.notes = value_.notes;
    }
    void undo(Site& s) override {
      s.name = old_.name;
      s.notes = old_.notes;
    }

   private:
    Info value_, old_;
  };
  return std::make_unique<SetInfo>(Info{std::move(name), std::move(notes)});
}

std::unique_ptr<SiteCommand> setCamera(const CameraIntrinsics& camera) {
  return std::make_unique<ChangeCommand<CameraIntrinsics>>(
      "Set camera", [](Site& s) -> CameraIntrinsics& { return s.camera; }, camera);
}

std::unique_ptr<SiteCommand> setModels(std::vector<ModelRef> models) {
  return std::make_unique<ChangeCommand<std::vector<ModelRef>>>(
      "Set wireframe models", [](Site& s) -> std::vector<ModelRef>& { return s.models; },
      std::move(models));
}

std::unique_ptr<SiteCommand> setViewpoint(const Vec3& viewpointW) {
  class SetViewpoint : public ChangeCommand<Vec3> {
   public:
    using ChangeCommand<Vec3>::ChangeCommand;
    bool absorb(const SiteCommand& next) override {
      const auto* n = dynamic_cast<const SetViewpoint*>(&next);
      if (!n) return false;
      value_ = n->value_;  // keep old_: undo returns to before the whole run
      description_ = n->description_;
      return true;
    }
  };
  char text[128];
  std::snprintf(text, sizeof text, "Move the viewpoint to (%.3f, %.3f, %.3f) m", viewpointW.x(),
                viewpointW.y(), viewpointW.z());
  return std::make_unique<SetViewpoint>(
      text, [](Site& s) -> Vec3& { return s.viewpointW; }, viewpointW);
}

std::unique_ptr<SiteCommand> setAuthoredWith(std::optional<AuthoredWith> authoredWith) {
  std::string what = "Forget the source the site was authored on";
  if (authoredWith)
    what = std::string("Record the site's ") +
           (authoredWith->kind == AuthoredWith::Kind::kRecording ? "recording " : "panorama ") +
           authoredWith->path;
  return std::make_unique<ChangeCommand<std::optional<AuthoredWith>>>(
      what, [](Site& s) -> std::optional<AuthoredWith>& { return s.authoredWith; },
      std::move(authoredWith));
}

std::unique_ptr<SiteCommand> replaceSite(Site site, std::string description) {
  return std::make_unique<ChangeCommand<Site>>(
      std::move(description), [](Site& s) -> Site& { return s; }, std::move(site));
}

}  // namespace commands

}  // namespace vantage
