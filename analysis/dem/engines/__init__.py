"""dem/engines"""
