# radio: filled in by its issue
