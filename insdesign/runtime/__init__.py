"""insdesign.runtime."""
