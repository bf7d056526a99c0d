"""Drake diagram builders (``simulation``) and figures (``plotting``, no Drake import)."""
