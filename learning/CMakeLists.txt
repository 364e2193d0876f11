# learning: filled in by its issue
