"""sms layer."""
