// Edits of the open project (the simulator's settings, the models and where they sit) as
// commands on the site document's undo stack, so that one history covers the site and its
// project: Ctrl+Z undoes a new panorama as it undoes a landmark. A command holds the project
// it edits, which must outlive it (DocumentFiles owns both the project and the document).
// The command's Site& is not touched.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/authoring/project_file.h"
#include "core/site/site_document.h"

namespace vantage::project_commands {

// The whole source (its kind and every kind's settings).
std::unique_ptr<SiteCommand> setSource(Project& project, SourceSettings source,
                                       std::string description);
std::unique_ptr<SiteCommand> setPanorama(Project& project, std::string panorama);
std::unique_ptr<SiteCommand> setSensorProfile(Project& project, std::string profile);
std::unique_ptr<SiteCommand> setSeed(Project& project, uint64_t seed);
// The model list (added, removed); `description` names the step ("Add model tower.glb").
std::unique_ptr<SiteCommand> setModels(Project& project, std::vector<ProjectModel> models,
                                       std::string description);
// Model `index`'s units, up axis and placement; consecutive changes of one model merge into
// one step (a drag, typed digits). index < project.models.size().
std::unique_ptr<SiteCommand> setModelPlacement(Project& project, size_t index,
                                               const ModelPlacement& placement);

}  // namespace vantage::project_commands
