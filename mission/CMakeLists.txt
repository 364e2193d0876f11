# mission: filled in by its issue
