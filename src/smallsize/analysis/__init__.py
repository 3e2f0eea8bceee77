"""Match records and analytics: how goals were scored, passes, possession, fouls."""
