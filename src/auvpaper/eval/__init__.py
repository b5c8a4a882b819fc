"""Rolling out saved policies and measuring them."""
