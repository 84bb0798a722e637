#include "core/authoring/authoring_session.h"

#include "core/site/site_warnings.h"
#include "core/util/message_text.h"

namespace vantage {

namespace {

SourceFeedOptions feedOptions(const AuthoringSessionOptions& o) {
  SourceFeedOptions f;
  f.sensorHistorySec = o.sensorHistorySec;
  f.startPaused = o.startPaused;
  f.paced = o.pacedSource;
  f.allowedCameraPipeline = o.allowedCameraPipeline;
  return f;
}

// The pose to align with first: the calibrated one, else where the scripted head holds.
double initialThetaVW0Deg(const DocumentFiles& files) {
  const Site& site = files.site();
  if (site.calibrationInfo.calibrated) return site.calibration.thetaVW0Deg;
  const SourceSettings& source = files.project().source;
  return source.kind == SourceKind::kSimulator ? source.simulator.initialAzimuthDeg : 0.0;
}

}  // namespace

AuthoringSession::Parts::Parts(OpenedFiles opened, RecentFiles& recent, OperatorMessages& messages,
                               const AuthoringSessionOptions& options,
                               std::shared_ptr<PanoramaCache> panoramas)
    : files(std::move(opened), recent),
      wireframes(files.document(), files.modelFiles()),
      source(files.project().source, files.basePath(), files.site(), feedOptions(options),
             std::move(panoramas)),
      calibration(files.document(), source, wireframes, options.captureWindowSec,
                  initialThetaVW0Deg(files)),
      assistant(files.document(), source, wireframes, calibration),
      alignment(files.document(), source, wireframes, calibration),
      autoRefine(files.document(), wireframes, alignment),
      landmarks(files.document(), source, calibration),
      verification(files.document(), source),
      setup(files, source, wireframes, calibration, landmarks, assistant, verification, messages),
      trace(files, source, calibration, setup) {}

AuthoringSession::AuthoringSession(const AuthoringSessionOptions& options)
    : options_(options),
      recent_(options.recentFilesPath),
      folders_(options.rememberedFoldersPath),
      guard_(UnsavedWorkGuard::Hooks{
          [this] { return isOpen() && (files().dirty() || trace().unsaved()); },
          [this] {
            if (!trySave()) return false;
            // A trace never saved as a model is not lost unasked.
            if (!trace().unsaved()) return true;
            messages_.report(
                "the traced polylines are not saved as a model "
                "yet: Save model (W) in Trace mode, or Discard");
            return false;
          },
          [this] {
            if (isOpen()) files().discardUnsavedWork();
          },
          [this](const std::string& path) { openReporting(path); }}),
      panoramas_(makePanoramaCache()) {}

AuthoringSession::~AuthoringSession() = default;

Status AuthoringSession::open(const std::string& path) {
  OpenedFiles opened;
  try {
    opened = DocumentFiles::read(path);
  } catch (const std::exception& e) {
    // Not a project or a site: an image or a recording offers a spot instead of the
    // reader's message about bytes it did not expect.
    offer_ = newSpotOfferFor(path);
    return Failure{offer_ ? offer_->what : e.what()};
  }
  offer_.reset();
  parts_.reset();  // the old source stops before the new one starts
  parts_ = std::make_unique<Parts>(std::move(opened), recent_, messages_, options_, panoramas_);
  ++openCount_;
  if (!files().recoveryProblem().empty())
    messages_.report("recovery file: " + files().recoveryProblem());
  for (const std::string& problem : wireframes().problems()) messages_.report(problem);
  return Done{};
}

void AuthoringSession::openReporting(const std::string& path) {
  const Status opened = open(path);
  if (!opened && !offer_) messages_.report(opened.why());
}

std::string AuthoringSession::title() const {
  return isOpen() ? terminalSafe(files().title()) : "Vantage";
}

void AuthoringSession::update(double nowSec) {
  if (!isOpen()) return;
  if (const std::optional<FeedStep> step = source().takeNewest()) {
    verification().onFrame(*step);
    alignment().onFrame(*step);
  }
  setup().sync();
  trace().update();
  for (const std::string& w : source().takeWarnings()) messages_.report("warning: " + w);
  verification().poll();
  alignment().poll();
  autoRefine().poll();
  messages_.check(files().autosave(nowSec, options_.autosaveIntervalSec), "autosave failed");
}

bool AuthoringSession::waitForFrame(double nowSec) {
  if (!isOpen()) return false;
  const std::optional<FeedStep> step = source().waitNewest();
  if (!step) return false;
  verification().onFrame(*step);
  alignment().onFrame(*step);
  setup().sync();
  trace().update();
  verification().poll();
  alignment().poll();
  autoRefine().poll();
  messages_.check(files().autosave(nowSec, options_.autosaveIntervalSec), "autosave failed");
  return true;
}

bool AuthoringSession::trySave() {
  if (!isOpen()) return false;
  // The trace goes to the model it was saved as, before the project that lists it.
  if (trace().unsaved() && !trace().savedName().empty())
    messages_.check(trace().save(trace().savedName()), "traced model not saved");
  return messages_.check(files().save(), "not saved");
}

void AuthoringSession::undo() {
  if (!isOpen()) return;
  setup().cancelCameraChange();
  files().document().undo();
  setup().sync();  // an undone camera, panorama or model: the source and the drawing follow
}

void AuthoringSession::redo() {
  if (!isOpen()) return;
  setup().cancelCameraChange();
  files().document().redo();
  setup().sync();
}

void AuthoringSession::setSource(const SourceSettings& settings) {
  if (!isOpen()) return;
  verification().stop();
  files().setSourceSettings(settings);
  source().restart(settings, site());
}

void AuthoringSession::setManualHead(bool manual) {
  if (!isOpen() || source().settings().kind != SourceKind::kSimulator) return;
  if (manual == source().manualHead()) return;
  verification().stop();
  const Mat3 start = source().frameTruthR_VW().value_or(Ry(calibration().thetaVW0Deg()));
  source().switchHead(manual, site(), start);
  files().setSourceSettings(source().settings());
}

Result<SpotFiles> AuthoringSession::createSpot(const NewSpot& spot, bool replaceExisting) {
  Result<SpotFiles> written = writeNewSpot(spot, replaceExisting);
  if (written) guard_.requestOpen(written->projectPath);
  return written;
}

std::vector<SiteWarning> AuthoringSession::exportWarnings() const {
  std::vector<SiteWarning> out = siteWarnings(site());
  for (SiteWarning& w : verification().scoreWarnings()) out.push_back(std::move(w));
  return out;
}

void AuthoringSession::restoreRecovery() {
  if (!isOpen() || !files().recovery()) return;
  files().restoreRecovery();
  calibration().takeThetaVW0FromSite();
  setup().sync();
}

}  // namespace vantage
