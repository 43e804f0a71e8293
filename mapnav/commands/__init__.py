"""One module per CLI command; each defines `register(app)` and keeps heavy imports inside the command."""
