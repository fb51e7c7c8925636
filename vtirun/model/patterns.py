"""The built-in support patterns of a bearer on its trackbed (thesis §6.2.1, Fig. 6.8): five
multipliers of the trackbed modulus over the regions cess end, cess seat, centre, 6ft
seat, 6ft end. Kept apart from the bearer model so that validating a scenario reads them
without loading the model's numerics."""

#: support patterns over the five regions of Fig. 6.8 (outside the left seat, under it,
#: between the seats, under the right seat, outside it) as multipliers of the modulus.
#: The thesis shows them only as a figure; these multipliers are ours:
#: "variable 1" binds the centre (ballast migrated inwards), "variable 2" carries
#: the bearer under its rail seats.
PATTERNS = {"constant": (1.0, 1.0, 1.0, 1.0, 1.0),
            "variable 1": (0.5, 1.0, 1.5, 1.0, 0.5),
            "variable 2": (0.5, 1.5, 0.5, 1.5, 0.5)}
