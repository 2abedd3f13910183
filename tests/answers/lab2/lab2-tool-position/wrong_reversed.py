"""Wrong: the product in reverse order."""
def tool_position(q):
    M10, M21, M32, M43 = links(q)
    return (M43 @ M32 @ M21 @ M10)[:3, 3]
