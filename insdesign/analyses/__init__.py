"""insdesign.analyses."""
