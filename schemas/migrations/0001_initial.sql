-- Leaderboard database, schema version 1 (PRAGMA user_version = 1).
-- Times are Unix seconds (UTC). Secrets (API tokens, session ids) are stored only as
-- SHA-256 hex digests; passwords as libsodium crypto_pwhash_str (argon2id) strings.

CREATE TABLE users (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  password_hash TEXT,                  -- NULL: no web login until a password is set
  disabled INTEGER NOT NULL DEFAULT 0, -- 1: tokens, sessions and logins refused
  created_at INTEGER NOT NULL
);

CREATE TABLE api_tokens (
  id INTEGER PRIMARY KEY,
  user_id INTEGER NOT NULL REFERENCES users(id),
  token_sha256 TEXT NOT NULL UNIQUE,
  created_at INTEGER NOT NULL,
  revoked_at INTEGER                   -- NULL while valid
);
CREATE INDEX api_tokens_user ON api_tokens(user_id);

CREATE TABLE sessions (
  id_sha256 TEXT PRIMARY KEY,          -- digest of the HttpOnly cookie value
  user_id INTEGER NOT NULL REFERENCES users(id),
  csrf_token TEXT NOT NULL,            -- sent back in every form post
  created_at INTEGER NOT NULL,
  expires_at INTEGER NOT NULL
);

CREATE TABLE submissions (
  id INTEGER PRIMARY KEY,
  user_id INTEGER NOT NULL REFERENCES users(id),
  split TEXT NOT NULL CHECK (split IN ('val', 'test')),
  method TEXT NOT NULL,
  description TEXT NOT NULL DEFAULT '',
  paper_url TEXT NOT NULL DEFAULT '',
  code_url TEXT NOT NULL DEFAULT '',
  public INTEGER NOT NULL DEFAULT 0,
  content_sha256 TEXT NOT NULL,        -- the stored upload (decompressed text)
  file_name TEXT NOT NULL,
  validation_json TEXT NOT NULL,       -- the validation report at acceptance
  status TEXT NOT NULL DEFAULT 'queued'
    CHECK (status IN ('queued', 'running', 'finished', 'failed')),
  reason TEXT,                         -- for 'failed': what the user can do about it
  attempts INTEGER NOT NULL DEFAULT 0, -- claims so far
  lease_owner TEXT,                    -- worker holding the job while 'running'
  lease_expires_at INTEGER,            -- a running job past this is re-queued
  created_at INTEGER NOT NULL,
  started_at INTEGER,
  finished_at INTEGER,
  deleted_at INTEGER                   -- soft delete: still counts against the daily quota
);
CREATE INDEX submissions_queue ON submissions(status, id);
CREATE INDEX submissions_user ON submissions(user_id, split, created_at);

CREATE TABLE results (
  submission_id INTEGER PRIMARY KEY REFERENCES submissions(id),
  summary_json TEXT NOT NULL,          -- summary.json (schemas/summary.schema.json)
  summary_text TEXT NOT NULL,
  errors_text TEXT,                    -- `frame_id dt dr dcre` lines; val only, NULL for test
  worker TEXT NOT NULL,
  created_at INTEGER NOT NULL
);
