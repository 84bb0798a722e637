// The site being authored, edited only through commands on an undo stack. The GUI and
// vantage-site drive the very same commands (docs/site-format.md describes what is saved).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/site/site.h"

namespace vantage {

class SiteCommand {
 public:
  virtual ~SiteCommand() = default;
  // For menus and logs: "Set theta_SV to 12.30 deg".
  virtual std::string describe() const = 0;
  virtual void redo(Site& site) = 0;
  virtual void undo(Site& site) = 0;
  // Folds `next` (executed right after this one) into this command, so that a run of
  // arrow-key nudges is one undo step. Returns false when the two do not combine.
  virtual bool absorb(const SiteCommand& /*next*/) { return false; }
};

class SiteDocument {
 public:
  explicit SiteDocument(Site site = {});
  ~SiteDocument();
  SiteDocument(SiteDocument&&) noexcept;
  SiteDocument& operator=(SiteDocument&&) noexcept;

  const Site& site() const { return site_; }

  // Applies the command and records it; clears what could be redone. Inside a group the
  // command becomes part of the group's one undo step.
  void execute(std::unique_ptr<SiteCommand> command);

  // Grouped undo (ImHex's grouped operations): the commands executed between beginGroup()
  // and the matching endGroup() are one undo step named `description`. Groups nest (the
  // outermost one counts); an empty group records nothing, a group of one command records
  // that command. No undo or redo while a group is open.
  void beginGroup(std::string description);
  void endGroup();
  bool inGroup() const { return groupDepth_ > 0; }

  // beginGroup() for the lifetime of the object: `SiteDocument::Group g(doc, "Accept all");`
  class [[nodiscard]] Group {
   public:
    Group(SiteDocument& document, std::string description) : document_(document) {
      document_.beginGroup(std::move(description));
    }
    ~Group() { document_.endGroup(); }
    Group(const Group&) = delete;
    Group& operator=(const Group&) = delete;

   private:
    SiteDocument& document_;
  };
  bool canUndo() const { return position_ > 0; }
  bool canRedo() const { return position_ < stack_.size(); }
  void undo();
  void redo();
  std::string undoDescription() const;  // empty when nothing to undo
  std::string redoDescription() const;

  // Dirty = differs from the last saved (or loaded) state, also after undo past a save.
  bool dirty() const;
  void markSaved();
  // Increases with every change (execute, undo, redo): views refresh when it moves.
  uint64_t revision() const { return revision_; }

 private:
  Site site_;
  std::vector<std::unique_ptr<SiteCommand>> stack_;
  size_t position_ = 0;  // commands [0, position_) are applied
  size_t savedPosition_ = 0;
  bool savedLost_ = false;  // the saved state was on a redo branch that got discarded
  uint64_t revision_ = 0;
  class GroupCommand;
  std::unique_ptr<GroupCommand> group_;  // the open group's commands, applied already
  int groupDepth_ = 0;
};

// The edits of the authoring workflow.
namespace commands {

// description: what the undo menu calls it.
std::unique_ptr<SiteCommand> setCalibration(const SensorCalibration& calibration,
                                            const CalibrationInfo& info,
                                            std::string description = "Calibrate sensor");
// Moves thetaSV and thetaTW together by eq. (11); consecutive calls merge into one step.
std::unique_ptr<SiteCommand> setThetaSV(double thetaSVDeg);
std::unique_ptr<SiteCommand> addLandmark(Landmark landmark);
std::unique_ptr<SiteCommand> removeLandmark(int id);
// Recapture or nudge: replaces the landmark with this id (template, direction, quality).
std::unique_ptr<SiteCommand> replaceLandmark(Landmark landmark);
// The same for an arrow-key nudge: consecutive nudges of one landmark merge into one step.
std::unique_ptr<SiteCommand> nudgeLandmark(Landmark landmark);
std::unique_ptr<SiteCommand> renameLandmark(int id, std::string label);
std::unique_ptr<SiteCommand> setLandmarkEnabled(int id, bool enabled);
std::unique_ptr<SiteCommand> setMatcher(const SiteMatcher& matcher);
std::unique_ptr<SiteCommand> setSiteInfo(std::string name, std::string notes);
std::unique_ptr<SiteCommand> setCamera(const CameraIntrinsics& camera);
std::unique_ptr<SiteCommand> setModels(std::vector<ModelRef> models);
// The viewpoint in W, metres; consecutive calls merge into one step (a drag, typed digits).
std::unique_ptr<SiteCommand> setViewpoint(const Vec3& viewpointW);
// The source the site was authored on (what the tool opens a bare site on); nullopt: none.
std::unique_ptr<SiteCommand> setAuthoredWith(std::optional<AuthoredWith> authoredWith);
// Replaces the whole site, e.g. with the unsaved work found in a recovery file.
std::unique_ptr<SiteCommand> replaceSite(Site site, std::string description);

}  // namespace commands

}  // namespace vantage
