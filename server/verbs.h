// The `rio10` verbs implemented in server/ (see eval/verbs.h for the conventions).
#pragma once

namespace rio10 {

}  // namespace rio10
