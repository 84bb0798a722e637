#include "core/authoring/unsaved_work_guard.h"

namespace vantage {

void UnsavedWorkGuard::requestOpen(const std::string& path) {
  if (hooks_.dirty()) {
    pending_ = GuardedAction::kOpen;
    pendingPath_ = path;
    return;
  }
  hooks_.open(path);
}

void UnsavedWorkGuard::requestQuit() {
  if (hooks_.dirty()) {
    pending_ = GuardedAction::kQuit;
    return;
  }
  quitApproved_ = true;
}

void UnsavedWorkGuard::answer(UnsavedAnswer answer) {
  const GuardedAction action = pending_;
  pending_ = GuardedAction::kNone;
  if (action == GuardedAction::kNone || answer == UnsavedAnswer::kCancel) return;
  if (answer == UnsavedAnswer::kSave) {
    if (!hooks_.save()) return;  // nothing is discarded when the save failed
  } else {
    hooks_.discard();
  }
  if (action == GuardedAction::kQuit) quitApproved_ = true;
  if (action == GuardedAction::kOpen) hooks_.open(pendingPath_);
}

}  // namespace vantage
