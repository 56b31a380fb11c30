"""insdesign.core."""
