"""insdesign.models."""
