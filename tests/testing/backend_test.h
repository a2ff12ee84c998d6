// The fixture of tests that run on both database backends: SetUp fills `database_` with the
// SQLite file in the test's temp dir or a fresh PostgreSQL database's URI, and skips with the
// reason when PostgreSQL is not available. A subclass's SetUp calls BackendTest::SetUp() first
// and returns when IsSkipped(). RIO10_INSTANTIATE_BACKENDS(Fixture) runs a suite on both.
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10::testing {

class BackendTest : public ::testing::TestWithParam<DbBackend> {
 protected:
  void SetUp() override {
    std::string why;
    const std::optional<std::string> location =
        TestDatabaseLocation(GetParam(), dir_ / "lb.sqlite", why);
    if (!location) GTEST_SKIP() << why;
    database_ = *location;
  }

  TempDir dir_;
  std::string database_;  // an SQLite file's path or a libpq URI
};

// A PostgreSQL-only fixture: `cluster_` (to stop and start) and a fresh database `uri_`.
class PostgresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    cluster_ = PostgresCluster::Shared(why);
    if (cluster_ == nullptr) GTEST_SKIP() << why;
    uri_ = cluster_->NewDatabaseUri();
  }

  PostgresCluster* cluster_ = nullptr;
  std::string uri_;
};

}  // namespace rio10::testing

// Cases named Backends/FIXTURE.CASE/Sqlite and .../Postgres.
#define RIO10_INSTANTIATE_BACKENDS(fixture)                                           \
  INSTANTIATE_TEST_SUITE_P(Backends, fixture,                                         \
                           ::testing::Values(::rio10::testing::DbBackend::kSqlite,    \
                                             ::rio10::testing::DbBackend::kPostgres), \
                           ::rio10::testing::DbBackendName())
