// The registry of initial-condition models: each has a name, a one-line description,
// a function declaring its parameters and one making the particles.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

struct IcModel {
  std::string name;
  std::string description;
  std::function<void(Parameters&)> declare;
  std::function<Snapshot(const Parameters&)> make;
};

/// All built-in models (listed explicitly: no static-initialisation tricks).
const std::vector<IcModel>& ic_models();
/// The model called `name`; InputError listing the valid names otherwise.
const IcModel& ic_model(const std::string& name);

}  // namespace protogal
