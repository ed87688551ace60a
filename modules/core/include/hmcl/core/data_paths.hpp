// Where an app finds hmcl's own files (default configs, robot models) without a source path baked
// into the binary: $HMCL_DATA_DIR if set, else the first `share/hmcl` folder beside the executable
// or above it (installed: PREFIX/bin/../share/hmcl; build tree: build/share/hmcl, which CMake links
// to the source's config/). Moving an installed prefix or a build tree keeps working.
#pragma once

#include <string>

namespace hmcl {

// The data folder (e.g. "/usr/local/share/hmcl"); throws std::runtime_error saying where it looked.
std::string dataDir();
// dataDir() + "/" + relative, e.g. dataFile("config/sim/default.yaml").
std::string dataFile(const std::string& relative);

}  // namespace hmcl
