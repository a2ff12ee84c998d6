-- Schema version 2 on PostgreSQL (../0002_submission_convention.sql): the pose convention of
-- each upload.

ALTER TABLE submissions ADD COLUMN convention TEXT NOT NULL DEFAULT 'camera-to-world'
  CHECK (convention IN ('camera-to-world', 'world-to-camera', 'kapture'));
