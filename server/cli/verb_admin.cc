// `rio10 admin`: accounts of the leaderboard database.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "eval/cli_grammar/cli_grammar.h"

#include "server/accounts.h"
#include "server/cli/verbs.h"
#include "submissions/leaderboard_db.h"

namespace rio10 {

int RunAdmin(int argc, char** argv) {
  CLI::App app{"Manage leaderboard accounts", "rio10 admin"};
  std::string db_path;
  std::string name;
  bool quiet = false, json = false;
  app.add_option("--db", db_path,
                 "leaderboard database: an SQLite file (created if missing) or a PostgreSQL "
                 "URI postgresql://USER@HOST/DB")
      ->required();
  cli::AddQuiet(app, quiet);
  cli::AddJson(app, json, "list: the users");
  app.require_subcommand(1);
  CLI::App* add = app.add_subcommand("add-user", "create a user and print its API token (once)");
  add->add_option("NAME", name, "user name: 1-40 of [A-Za-z0-9_.-]")->required();
  CLI::App* reset = app.add_subcommand("reset-token", "revoke the user's tokens, print a new one");
  reset->add_option("NAME", name)->required();
  CLI::App* disable = app.add_subcommand("disable", "refuse the user's tokens and logins");
  disable->add_option("NAME", name)->required();
  CLI::App* password =
      app.add_subcommand("set-password", "set the web password (read from the first stdin line)");
  password->add_option("NAME", name)->required();
  CLI::App* list = app.add_subcommand("list", "list users");
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  Expected<sql::Database> db = OpenLeaderboardDatabase(db_path);
  if (!db.ok()) {
    std::fprintf(stderr, "rio10 admin: %s\n", db.message().c_str());
    return cli::kExitFailed;
  }
  const std::int64_t now = std::chrono::duration_cast<std::chrono::seconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  auto fail = [](const std::string& message) {
    std::fprintf(stderr, "rio10 admin: %s\n", message.c_str());
    return cli::kExitFailed;
  };
  if (add->parsed() || reset->parsed()) {
    Expected<NewToken> token = add->parsed() ? AddUser(*db, name, now) : ResetToken(*db, name, now);
    if (!token.ok()) return fail(token.message());
    if (!quiet) {
      std::fprintf(stderr, "API token of %s (shown once; only its hash is stored):\n",
                   token->user.name.c_str());
    }
    std::printf("%s\n", token->token.c_str());  // the result, printed even with --quiet
    return cli::kExitOk;
  }
  if (disable->parsed()) {
    Status status = DisableUser(*db, name);
    if (!status.ok()) return fail(status.message());
    if (!quiet) std::printf("disabled %s\n", name.c_str());
    return cli::kExitOk;
  }
  if (password->parsed()) {
    std::string secret;
    std::getline(std::cin, secret);
    Status status = SetPassword(*db, name, secret);
    if (!status.ok()) return fail(status.message());
    if (!quiet) std::printf("password of %s set\n", name.c_str());
    return cli::kExitOk;
  }
  if (list->parsed()) {
    Expected<std::vector<User>> users = ListUsers(*db);
    if (!users.ok()) return fail(users.message());
    if (json) {
      nlohmann::json rows = nlohmann::json::array();
      for (const User& user : *users) {
        rows.push_back({{"id", user.id},
                        {"name", user.name},
                        {"disabled", user.disabled},
                        {"has_password", user.has_password}});
      }
      std::printf("%s\n", rows.dump(1).c_str());
      return cli::kExitOk;
    }
    std::printf("%-6s %-40s %-9s %-8s\n", "id", "name", "state", "password");
    for (const User& user : *users) {
      std::printf("%-6lld %-40s %-9s %-8s\n", static_cast<long long>(user.id), user.name.c_str(),
                  user.disabled ? "disabled" : "active", user.has_password ? "yes" : "no");
    }
    return cli::kExitOk;
  }
  return cli::kExitUsage;
}

}  // namespace rio10
