"""stub"""
def register(sub): pass
