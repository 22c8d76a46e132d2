"""pmp layer."""
