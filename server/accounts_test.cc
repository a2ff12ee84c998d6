// Accounts on a real database, an SQLite file in a temp dir and a fresh PostgreSQL database:
// users and API tokens (issued, stored hashed, revoked), passwords (argon2id hashes,
// verification) and sessions (created, looked up, expired, deleted), two creations of one
// name racing, plus the secret helpers.
#include "server/accounts.h"

#include <gtest/gtest.h>

#include <set>
#include <thread>
#include <vector>

#include "submissions/crypto.h"
#include "submissions/leaderboard_db.h"
#include "submissions/upload_store.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_backend_test.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

constexpr std::int64_t kNow = 1'700'000'000;

bool IsLowerHex(const std::string& text) {
  return text.find_first_not_of("0123456789abcdef") == std::string::npos;
}

class AccountsTest : public testing::LeaderboardBackendTest {
 protected:
  std::string Text(const std::string& sql) {
    sql::Query q(db_->Prepare(sql));
    EXPECT_TRUE(*q.Step()) << sql;
    return q.GetString(0);
  }
  std::optional<User> ByToken(const std::string& token) {
    Expected<std::optional<User>> user = AuthenticateToken(*db_, token);
    EXPECT_TRUE(user.ok()) << user.message();
    return user.ok() ? *user : std::nullopt;
  }
  std::optional<User> ByPassword(const std::string& name, const std::string& password) {
    Expected<std::optional<User>> user = VerifyPassword(*db_, name, password);
    EXPECT_TRUE(user.ok()) << user.message();
    return user.ok() ? *user : std::nullopt;
  }
  std::optional<Session> Lookup(const std::string& cookie, std::int64_t now) {
    Expected<std::optional<Session>> session = LookupSession(*db_, cookie, now);
    EXPECT_TRUE(session.ok()) << session.message();
    return session.ok() ? *session : std::nullopt;
  }
};

TEST(UserNames, AllowLettersDigitsAndPunctuationWithinForty) {
  EXPECT_TRUE(IsValidUserName("ann"));
  EXPECT_TRUE(IsValidUserName("a.b-c_9"));
  EXPECT_TRUE(IsValidUserName(std::string(40, 'x')));
  EXPECT_FALSE(IsValidUserName(""));
  EXPECT_FALSE(IsValidUserName(std::string(41, 'x')));
  EXPECT_FALSE(IsValidUserName("-ann"));
  EXPECT_FALSE(IsValidUserName("ann smith"));
}

TEST_P(AccountsTest, AddUserIssuesATokenThatIsStoredOnlyAsItsDigest) {
  Expected<NewToken> ann = AddUser(*db_, "ann", kNow);
  ASSERT_TRUE(ann.ok()) << ann.message();
  EXPECT_EQ(ann->user.name, "ann");
  EXPECT_EQ(ann->user.created_at, kNow);
  ASSERT_EQ(ann->token.size(), 70u);
  EXPECT_EQ(ann->token.rfind("rio10_", 0), 0u);
  EXPECT_TRUE(IsLowerHex(ann->token.substr(6)));
  EXPECT_EQ(Text("SELECT token_sha256 FROM api_tokens"), Sha256Hex(ann->token));
  EXPECT_EQ(Text("SELECT COUNT(*) FROM api_tokens WHERE token_sha256 LIKE 'rio10_%'"), "0");

  const std::optional<User> user = ByToken(ann->token);
  ASSERT_TRUE(user);
  EXPECT_EQ(user->id, ann->user.id);
  std::string mistyped = ann->token;
  mistyped.back() = mistyped.back() == '0' ? '1' : '0';
  EXPECT_FALSE(ByToken(mistyped));
  EXPECT_FALSE(ByToken(ann->token.substr(6)));  // without the prefix
  EXPECT_FALSE(ByToken(""));
}

TEST_P(AccountsTest, NamesAreUniqueAndChecked) {
  ASSERT_TRUE(AddUser(*db_, "ann", kNow).ok());
  const Expected<NewToken> again = AddUser(*db_, "ann", kNow);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.message().find("already exists"), std::string::npos);
  EXPECT_FALSE(AddUser(*db_, "bad name", kNow).ok());
  Expected<std::vector<User>> users = ListUsers(*db_);
  ASSERT_TRUE(users.ok());
  ASSERT_EQ(users->size(), 1u);
  EXPECT_FALSE((*users)[0].has_password);
}

// Two `rio10 admin add-user ann` at once, each on its own connection: exactly one creates ann,
// the other gets the message of a name that exists (PostgreSQL used to give libpq's raw
// "duplicate key value violates unique constraint").
TEST_P(AccountsTest, TwoCreationsOfOneNameAtOnceMakeOneUserAndOneClearRefusal) {
  const bool postgres = GetParam() == testing::DbBackend::kPostgres;
  std::vector<sql::Database> connections;
  for (int i = 0; i < 3; ++i) {
    Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    connections.push_back(std::move(*db));
  }
  sql::Database& holder = connections[2];
  // PostgreSQL: both must find no 'ann' before either inserts. A SHARE lock on users lets their
  // reads through and holds their INSERTs until both wait (SQLite's BEGIN IMMEDIATE serialises
  // the two whatever the timing).
  if (postgres) {
    ASSERT_TRUE(holder.Exec("BEGIN; LOCK TABLE users IN SHARE MODE").ok());
  }
  std::optional<Expected<NewToken>> outcomes[2];
  std::vector<std::thread> creators;
  for (int i = 0; i < 2; ++i) {
    creators.emplace_back([&, i] { outcomes[i].emplace(AddUser(connections[i], "ann", kNow)); });
  }
  if (postgres) {
    std::int64_t waiting = 0;
    for (int poll = 0; poll < 800 && waiting < 2; ++poll) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      waiting = *sql::QueryInt64(
          holder,
          "SELECT COUNT(*) FROM pg_locks WHERE NOT granted AND relation = 'users'::regclass");
    }
    EXPECT_EQ(waiting, 2) << "both INSERTs should wait for the lock";
    ASSERT_TRUE(holder.Exec("COMMIT").ok());
  }
  for (std::thread& creator : creators) creator.join();
  ASSERT_TRUE(outcomes[0] && outcomes[1]);
  const int created = (outcomes[0]->ok() ? 1 : 0) + (outcomes[1]->ok() ? 1 : 0);
  ASSERT_EQ(created, 1);
  const Expected<NewToken>& refused = outcomes[0]->ok() ? *outcomes[1] : *outcomes[0];
  EXPECT_EQ(refused.message(),
            "a user named 'ann' already exists (use reset-token for a new token)");
  Expected<std::vector<User>> users = ListUsers(*db_);
  ASSERT_TRUE(users.ok());
  EXPECT_EQ(users->size(), 1u);
  const Expected<NewToken>& made = outcomes[0]->ok() ? *outcomes[0] : *outcomes[1];
  EXPECT_TRUE(ByToken(made->token));
}

TEST_P(AccountsTest, ResetTokenRevokesEveryOldTokenAndIssuesANewOne) {
  Expected<NewToken> first = AddUser(*db_, "ann", kNow);
  ASSERT_TRUE(first.ok());
  Expected<NewToken> second = ResetToken(*db_, "ann", kNow + 10);
  ASSERT_TRUE(second.ok()) << second.message();
  EXPECT_NE(second->token, first->token);
  EXPECT_FALSE(ByToken(first->token));
  ASSERT_TRUE(ByToken(second->token));
  EXPECT_EQ(ByToken(second->token)->name, "ann");
  EXPECT_EQ(Text("SELECT revoked_at FROM api_tokens WHERE token_sha256 = '" +
                 Sha256Hex(first->token) + "'"),
            std::to_string(kNow + 10));
  EXPECT_FALSE(ResetToken(*db_, "nobody", kNow).ok());
}

TEST_P(AccountsTest, PasswordsAreHashedWithArgon2idAndVerified) {
  ASSERT_TRUE(AddUser(*db_, "ann", kNow).ok());
  ASSERT_TRUE(AddUser(*db_, "ben", kNow).ok());
  EXPECT_FALSE(SetPassword(*db_, "ann", "short").ok());
  EXPECT_FALSE(SetPassword(*db_, "nobody", "long enough").ok());
  ASSERT_TRUE(SetPassword(*db_, "ann", "correct horse").ok());
  const std::string hash = Text("SELECT password_hash FROM users WHERE name = 'ann'");
  EXPECT_EQ(hash.rfind("$argon2id$", 0), 0u) << hash;
  EXPECT_EQ(hash.find("correct horse"), std::string::npos);

  const std::optional<User> ann = ByPassword("ann", "correct horse");
  ASSERT_TRUE(ann);
  EXPECT_EQ(ann->name, "ann");
  EXPECT_TRUE(ann->has_password);
  EXPECT_FALSE(ByPassword("ann", "correct horsE"));
  EXPECT_FALSE(ByPassword("ben", "correct horse"));     // no password set
  EXPECT_FALSE(ByPassword("nobody", "correct horse"));  // unknown name
}

TEST_P(AccountsTest, SessionsAreFoundUntilTheyExpireOrAreDeleted) {
  Expected<NewToken> ann = AddUser(*db_, "ann", kNow);
  ASSERT_TRUE(ann.ok());
  Expected<Session> session = CreateSession(*db_, ann->user, kNow, 3600);
  ASSERT_TRUE(session.ok()) << session.message();
  ASSERT_EQ(session->cookie_value.size(), 64u);
  EXPECT_TRUE(IsLowerHex(session->cookie_value));
  EXPECT_EQ(session->csrf_token.size(), 64u);
  EXPECT_NE(session->csrf_token, session->cookie_value);
  EXPECT_EQ(session->expires_at, kNow + 3600);
  EXPECT_EQ(Text("SELECT id_sha256 FROM sessions"), Sha256Hex(session->cookie_value));

  const std::optional<Session> found = Lookup(session->cookie_value, kNow + 3599);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->user.name, "ann");
  EXPECT_EQ(found->csrf_token, session->csrf_token);
  EXPECT_TRUE(found->cookie_value.empty());                  // the secret is not read back
  EXPECT_FALSE(Lookup(session->cookie_value, kNow + 3600));  // expired
  EXPECT_FALSE(Lookup(session->csrf_token, kNow));           // another secret
  EXPECT_FALSE(Lookup("abc", kNow));

  Expected<Session> other = CreateSession(*db_, ann->user, kNow, 3600);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(DeleteSession(*db_, session->cookie_value).ok());
  EXPECT_FALSE(Lookup(session->cookie_value, kNow));
  EXPECT_TRUE(Lookup(other->cookie_value, kNow));  // only that session ended
}

TEST_P(AccountsTest, DisablingAUserRefusesTokensSessionsAndLogins) {
  Expected<NewToken> ann = AddUser(*db_, "ann", kNow);
  ASSERT_TRUE(ann.ok());
  ASSERT_TRUE(SetPassword(*db_, "ann", "correct horse").ok());
  Expected<Session> session = CreateSession(*db_, ann->user, kNow, 3600);
  ASSERT_TRUE(session.ok());
  ASSERT_TRUE(DisableUser(*db_, "ann").ok());
  EXPECT_FALSE(ByToken(ann->token));
  EXPECT_FALSE(Lookup(session->cookie_value, kNow));
  EXPECT_FALSE(ByPassword("ann", "correct horse"));
  EXPECT_EQ(Text("SELECT COUNT(*) FROM sessions"), "0");
  EXPECT_FALSE(DisableUser(*db_, "nobody").ok());
}

// A new password or a new token ends the web sessions (they used to survive both).
TEST_P(AccountsTest, NewCredentialsEndTheSessions) {
  Expected<NewToken> ann = AddUser(*db_, "ann", kNow);
  ASSERT_TRUE(ann.ok());
  Expected<Session> before_password = CreateSession(*db_, ann->user, kNow, 3600);
  ASSERT_TRUE(before_password.ok());
  ASSERT_TRUE(SetPassword(*db_, "ann", "correct horse").ok());
  EXPECT_FALSE(Lookup(before_password->cookie_value, kNow));
  Expected<Session> before_token = CreateSession(*db_, ann->user, kNow, 3600);
  ASSERT_TRUE(before_token.ok());
  EXPECT_TRUE(Lookup(before_token->cookie_value, kNow));
  ASSERT_TRUE(ResetToken(*db_, "ann", kNow).ok());
  EXPECT_FALSE(Lookup(before_token->cookie_value, kNow));
  EXPECT_TRUE(ByPassword("ann", "correct horse"));
}

RIO10_INSTANTIATE_BACKENDS(AccountsTest);

TEST(Secrets, CompareInFullAndAreRandomHex) {
  EXPECT_TRUE(SecretsEqual("abc", "abc"));
  EXPECT_FALSE(SecretsEqual("abc", "abd"));
  EXPECT_FALSE(SecretsEqual("abc", "abcd"));
  std::set<std::string> tokens;
  for (int i = 0; i < 20; ++i) {
    const std::string token = RandomHexToken(16);
    EXPECT_EQ(token.size(), 32u);
    EXPECT_TRUE(IsLowerHex(token));
    tokens.insert(token);
  }
  EXPECT_EQ(tokens.size(), 20u);
}

}  // namespace
}  // namespace rio10
