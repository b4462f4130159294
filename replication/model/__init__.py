"""The reward-mediated model of paper §3: Eqs. (1)-(5), batched over a seed axis."""
