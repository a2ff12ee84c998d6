-- Leaderboard database, schema version 3: facts `rio10 serve` records for the workers, such as
-- the fingerprint of the dataset it validates against (a worker with another dataset refuses
-- to claim jobs). Uploads stay in the upload folder with SQLite (PostgreSQL keeps them in an
-- uploads table: postgresql/0003_shared_storage.sql).

CREATE TABLE deployment (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL,
  updated_at INTEGER NOT NULL
);
