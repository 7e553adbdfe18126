"""hand package."""
