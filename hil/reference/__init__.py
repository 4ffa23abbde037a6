"""float64 reference implementations (numpy) that every firmware result is checked against."""
