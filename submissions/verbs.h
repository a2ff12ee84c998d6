// The `rio10` verbs implemented in submissions/ (see eval/verbs.h for the conventions).
#pragma once

namespace rio10 {

}  // namespace rio10
