"""roadside.occupant"""
