"""wave layer (see DESIGN.md)."""
