"""antpath service layer: CLI, REST API, storage and MCAP recording (the only I/O)."""
