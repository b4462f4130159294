"""The simulated NAO H25 in PyBullet: body, scene, familiar-size perception, reaching, walking."""
