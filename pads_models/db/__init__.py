"""The study database: runs written completely or not at all (``store``), read-only SQL over
them (``query``), runs side by side (``compare``) and as files (``export``)."""
