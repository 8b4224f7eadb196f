"""Command logs in and output logs out: the exact CSV reader and writer (:mod:`.commands`), the
chunked readers and writers of every log format, and the batch replay through the mixer."""
