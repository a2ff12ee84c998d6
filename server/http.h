// The one include of cpp-httplib for the project. <resolv.h>, which httplib includes, defines
// a macro `_res` that breaks Eigen's product headers; Eigen/Core comes first here, so files
// may include this header in any order.
#pragma once

#include <Eigen/Core>
#include <httplib.h>
