// The `rio10` verbs implemented in submissions/ (see eval/cli/verbs.h for the conventions).
#pragma once

namespace rio10 {

int RunValidate(int argc, char** argv);  // submissions/verb_validate.cc

}  // namespace rio10
