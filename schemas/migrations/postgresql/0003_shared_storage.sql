-- Schema version 3 on PostgreSQL: what workers on other hosts need from the database.
-- uploads: the stored pose files (gzip of the text, keyed by the SHA-256 of the text), so any
-- worker reads them. deployment: facts `rio10 serve` records for the workers, such as the
-- fingerprint of the dataset it validates against (a worker with another dataset refuses to
-- claim jobs).

CREATE TABLE uploads (
  content_sha256 TEXT PRIMARY KEY,
  gzip_bytes BYTEA NOT NULL,
  created_at BIGINT NOT NULL
);

CREATE TABLE deployment (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL,
  updated_at BIGINT NOT NULL
);
