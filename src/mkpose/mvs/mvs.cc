#include "mkpose/mvs/mvs.h"

#include "mkpose/util/options.h"

namespace mkpose {

void MvsOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".enabled", &enabled,
         "multi-view voting and the refined graph (false: the naive graph baseline)");
  vote.Register(r, prefix);
  flow.Register(r, prefix + ".flow");
  label.Register(r, prefix + ".label");
  refine.Register(r, prefix + ".refine");
  hands.Register(r, prefix + ".hands");
}

bool MvsOptions::Check(std::string* why) const {
  return label.Check(why) && flow.Check(why) && vote.Check(why) && refine.Check(why) &&
         hands.Check(why);
}

}  // namespace mkpose
