// The question before unsaved work is lost: opening another file or quitting with unsaved
// changes asks first (Save, Discard or Cancel) and goes on with the answer.
#pragma once

#include <functional>
#include <string>

namespace vantage {

// What a question about unsaved work is for.
enum class GuardedAction { kNone, kOpen, kQuit };
enum class UnsavedAnswer { kSave, kDiscard, kCancel };

class UnsavedWorkGuard {
 public:
  // What the guard works with: whether there is unsaved work, saving it (false when the
  // save failed: nothing is discarded then), discarding it, and opening a file.
  struct Hooks {
    std::function<bool()> dirty;
    std::function<bool()> save;
    std::function<void()> discard;
    std::function<void(const std::string&)> open;
  };
  explicit UnsavedWorkGuard(Hooks hooks) : hooks_(std::move(hooks)) {}

  // Opens `path` or quits, after asking when there is unsaved work: then question() is
  // set until answer() is called.
  void requestOpen(const std::string& path);
  void requestQuit();
  GuardedAction question() const { return pending_; }
  const std::string& pendingPath() const { return pendingPath_; }
  void answer(UnsavedAnswer answer);
  bool quitApproved() const { return quitApproved_; }

 private:
  Hooks hooks_;
  GuardedAction pending_ = GuardedAction::kNone;
  std::string pendingPath_;
  bool quitApproved_ = false;
};

}  // namespace vantage
