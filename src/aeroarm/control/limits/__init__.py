"""QP limits: each turns a physical bound into linear inequality rows G @ nu_dot <= h."""
