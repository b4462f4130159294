"""The paper's robot and model claims (the infant claims live in ``data/infants/claims.json``)."""

ROBOT_CLAIMS = [
    {"id": "border", "claim": "The border of the robot's reachable space is about 21 cm and emerges "
     "during learning", "section": "§3, §4.2"},
    {"id": "exp1", "claim": "Before walking, the robot reaches for balls at 13 and 15 cm (and at the "
     "21 cm border) but not at 23 and 26 cm", "section": "§4.2-4.3, Fig. 4a"},
    {"id": "exp1_infants", "claim": "Exp. 1 closely matches 12-month-old non-walking infants",
     "section": "§4.3, Fig. 4a"},
    {"id": "exp2", "claim": "After walking is learned (walking blocked at test), previously "
     "unreachable distances become reachable", "section": "§4.4, Fig. 4b"},
    {"id": "walk", "claim": "With walking enabled the robot walked, reached and grasped in all "
     "cases, reaching error below 1 cm", "section": "§4.4"},
    {"id": "length", "claim": "The reach network needs about 50,000 training steps", "section": "§4"},
]
