-- Leaderboard database, schema version 2: the pose convention of each upload, as chosen with
-- the `convention` field (`rio10 submit --convention`). The worker parses the stored upload
-- with it; rows from version 1 were all read as camera-to-world.

ALTER TABLE submissions ADD COLUMN convention TEXT NOT NULL DEFAULT 'camera-to-world'
  CHECK (convention IN ('camera-to-world', 'world-to-camera', 'kapture'));
