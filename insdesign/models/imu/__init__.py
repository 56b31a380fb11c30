"""insdesign.models.imu."""
