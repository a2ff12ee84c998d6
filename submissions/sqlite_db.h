// The SQLite backend of the storage interface (sql_db.h), after MapLibre Native's sqlite3.hpp
// (STYLE.md): statements prepared once and cached by SQL text. No sqlite3 type appears here.
// SQLite "multi-thread" mode: one connection per thread.
#pragma once

#include <filesystem>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10::sqlite {

enum class OpenMode { kReadWriteCreate, kReadWrite, kReadOnly };

// Opens (or creates) the file. Fails with SQLite's message naming the path.
Expected<sql::Database> Open(const std::filesystem::path& path,
                             OpenMode mode = OpenMode::kReadWriteCreate);

}  // namespace rio10::sqlite
