// Auto-refine: theta_SV (or the whole mounting) fitted to the image's edges over the views
// the head has looked at so far (core/calibration/edge_refinement.h), on a worker thread so
// the frame loop goes on, and applied as one undo step when it finishes.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "core/authoring/action_result.h"
#include "core/authoring/alignment_score.h"
#include "core/authoring/site_wireframes.h"
#include "core/calibration/edge_refinement.h"
#include "core/site/site_document.h"

namespace vantage {

// A fit less certain than this (1 sigma of theta_SV) is shown but not applied, as
// vantage-site estimate-theta-sv refuses one (docs/calibration.md).
inline constexpr double kMaxAppliedSigmaDeg = 1.0;

// One auto-refine: what it started from, the fit and what became of it.
struct AutoRefineRun {
  CalibrationRefinement refinement = CalibrationRefinement::kThetaSV;
  SensorCalibration before;
  EdgeFit fit;
  bool applied = false;
  std::string message;  // for the operator: the result, or why it was not applied
  double fitSec = 0.0;  // how long the fit took (wall time)
};

class AutoRefine {
 public:
  // The arguments must outlive this object.
  AutoRefine(SiteDocument& document, const SiteWireframes& wireframes, const AlignmentScore& score,
             const EdgeFitOptions& options = {});
  ~AutoRefine();  // stops a running fit and waits for it
  AutoRefine(const AutoRefine&) = delete;
  AutoRefine& operator=(const AutoRefine&) = delete;

  // Starts the fit over the views kept so far; fails when not calibrated, without a model,
  // while a fit runs, or with too few views (the advice says what to do).
  Status start(CalibrationRefinement refinement);
  bool running() const { return job_ != nullptr; }
  // Once per UI frame: a finished fit is applied as one undo step ("Auto-refine theta_SV to
  // -2.93 deg"), unless it failed, is less certain than kMaxAppliedSigmaDeg or the
  // calibration changed while it ran.
  void poll();
  // Blocks until the running fit has finished, then polls (tests and scripted drivers).
  void wait();
  const std::optional<AutoRefineRun>& last() const { return last_; }
  const EdgeFitOptions& options() const { return options_; }

 private:
  struct Job;
  void finish();

  SiteDocument& document_;
  const SiteWireframes& wireframes_;
  const AlignmentScore& score_;
  EdgeFitOptions options_;
  std::shared_ptr<Job> job_;
  std::thread thread_;
  std::optional<AutoRefineRun> last_;
};

}  // namespace vantage
