"""What the ROSflight firmware does: parameter schema, canned tables, the firmware mixer."""
